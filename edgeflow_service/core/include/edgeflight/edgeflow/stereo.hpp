// Stereo height from the left and right x edge histograms (paper Sec. II-C).
//
// Global SAD over a FIXED set of left bins (so every disparity sums the same number of terms):
//   cost(d) = sum_{x in X} |left[x] - right[x-d]|,  d = d_min..d_max,
//   X = [1 + max(d_max,0), length-2 + min(d_min,0)]  (ends of the histograms are 0 and skipped).
// Raw disparity = argmin (ties to the smallest |d|) + sub-pixel; an argmin at d_min or d_max is
// invalid (the true minimum may lie outside the range). Corrected disparity = raw - offset.
// height = B * f / disparity, f = (w/2) / tan(FOV_x/2). With refine_iterations > 0 the SAD
// estimate is refined by Gauss-Newton (refine.hpp; kept only if it moves < 1 px).
#pragma once

#include <cstdint>
#include <span>

#include "edgeflight/edgeflow/config.hpp"
#include "edgeflight/edgeflow/types.hpp"

namespace edgeflight::edgeflow {

struct StereoParams {
  int disparity_min_px = -8;
  int disparity_max_px = 40;
  bool subpixel = true;
  SubpixelMethod method = SubpixelMethod::kParabola;
  int refine_iterations = 1;  // Gauss-Newton on the histograms after the SAD minimum (refine.hpp)
};

struct StereoMatch {
  bool valid = false;
  float raw_disparity_px = 0.f;
  float contrast = 0.f;  // (mean cost - min cost) / mean cost in [0, 1]
};

// The stereo parameters EdgeFlow uses for a Config (range, sub-pixel method, one GN step).
StereoParams stereo_params(const Config& config);

StereoMatch match_stereo(const HistValue* left_x, const HistValue* right_x, int length,
                         const StereoParams& params);

// (w/2) / tan(fov/2); NaN for non-positive width or fov outside (0, pi).
double focal_length_px(int width_px, double fov_rad);

// B*f/d; NaN when d is not positive and finite.
double height_from_disparity(double disparity_px, double baseline_m, double focal_px);

struct OffsetEstimate {
  bool valid = false;
  double offset_px = 0.0;  // median of (raw disparity - B*f/h)
  double mad_px = 0.0;     // median absolute deviation of those residuals (robust spread)
  int used = 0;            // samples with a finite disparity and a positive finite height
};

// Calibration from raw disparities with known heights (e.g. motion capture). Robust: median.
// Allocates (configuration-time routine).
OffsetEstimate estimate_disparity_offset(std::span<const double> raw_disparity_px,
                                         std::span<const double> height_m, double baseline_m,
                                         double focal_px);

// Same from stereo frame pairs: histograms + match_stereo with the config's range and method.
// Frames whose match is invalid are skipped. Allocates (configuration-time routine).
OffsetEstimate estimate_disparity_offset(std::span<const ImageView> left, std::span<const ImageView> right,
                                         std::span<const double> height_m, const Config& config);

}  // namespace edgeflight::edgeflow
