// EdgeFlow configuration: every tunable of the core, with its default (in-class initialiser).
// Checked once, in the EdgeFlow constructor (Config::validate); never per frame.
#pragma once

#include "edgeflight/config/param.hpp"
#include "edgeflight/edgeflow/height_filter.hpp"
#include "edgeflight/edgeflow/types.hpp"

namespace edgeflight::edgeflow {

struct Config {
  // Buffers are sized from these in the constructor; larger frames are rejected.
  int max_width = 128;
  int max_height = 96;

  int half_window = 9;  // W: SAD window is 2W+1 bins (the paper's 18-pixel window)
  int search = 10;      // D: displacements -D..D around the search centre
  bool subpixel = true;
  SubpixelMethod subpixel_method = SubpixelMethod::kParabola;
  GradientKind gradient = GradientKind::kCentralDifference;
  // Gauss-Newton refinement of the fitted line on the histograms (refine.hpp); removes the
  // pixel-locking bias of SAD interpolation. 0 iterations = the paper's method as is. Stereo uses
  // one step (enough there, measured).
  int refine_iterations = 2;
  LineFitKind fit = LineFitKind::kTrimmed;  // line through the displacements (line_fit.hpp)

  // Adaptive time horizon (ring of the last horizon_max histograms).
  int horizon_max = 10;  // N
  bool adaptive_horizon = true;  // false: always compare with the previous frame
  // Cross-axis limit: the x histogram sums rows, so motion along y replaces rows and decorrelates
  // it. Axis a's horizon n is limited so that the OTHER axis's accumulated shift |p_b|*n stays
  // within cross_axis_fraction * (extent of the image along b). See README / horizon.hpp.
  // 0 disables the limit: the paper's own-axis rule alone.
  float cross_axis_fraction = 0.05f;
  // Cross-axis compensation (n = 1 only): when the other axis moved by S >= cross_compensation_min_px
  // since the previous frame, the rows (columns) that entered / left the view are subtracted from
  // both histograms using edge strips up to cross_compensation_px deep. 0 disables. This is the
  // fallback when band compensation (below) has no band; strips are not computed where the
  // other axis moves >= 1.25 * band_compensation_min_px (bands cover that). 6 keeps the state
  // within 16 KiB next to the band ring (each strip level costs 896 B at 128x96).
  int cross_compensation_px = 6;
  float cross_compensation_min_px = 0.5f;
  // Long-horizon cross-axis compensation (n >= 2): while the other axis moves at least
  // band_compensation_min_px per frame and this axis is slower than 1 px/frame, every frame keeps
  // the part of its histogram summed over the band of rows (columns) that will leave the view
  // (up to band_compensation_fraction of the other axis's extent). A later frame is compared
  // with it over the common scene part only, so the horizon need not obey the cross-axis limit.
  // 0 disables (then the cross-axis limit applies as described above). Off by default: scored on
  // takes it was not calibrated on (`efctl eval --ablation`), it made the pooled MSE worse on both
  // axes, over the paper's method and in the full core.
  static constexpr float kBandCompensationDesignFraction = 0.25f;  // the value it was designed with
  float band_compensation_fraction = 0.f;
  float band_compensation_min_px = 1.5f;

  // Camera / stereo.
  double baseline_m = 0.06;
  double fov_x_rad = 57.4 * 3.14159265358979323846 / 180.0;
  double fov_y_rad = 44.5 * 3.14159265358979323846 / 180.0;
  bool stereo = true;
  int disparity_min_px = -8;  // raw (uncorrected) disparity search range, left x - right x
  int disparity_max_px = 40;
  double disparity_offset_px = 0.0;   // subtracted from the raw disparity (unrectified boards)
  double min_disparity_px = 0.25;     // corrected disparity below this -> height invalid
  HeightFilterConfig height_filter;   // stereo height over time (height_filter.hpp)

  // Quality scales (see quality.hpp for the formula).
  float texture_ref = 4.0f;       // mean |gradient| per pixel [gray levels] counted as full texture
  float residual_ref_px = 0.5f;   // line-fit RMS residual [px over the horizon] that halves quality

  // Throws std::invalid_argument naming the key, the bad value and the allowed range.
  void validate() const;  // config::ConfigError naming the key, the value and the allowed range
  bool operator==(const Config&) const = default;

  template <class V>
  void visit(V& v) {
    constexpr double kPi = 3.14159265358979323846;
    v("max_width", max_width, {.unit = "px", .min = 3, .max = kMaxImageWidth, .doc = "buffers sized for frames up to this width; larger frames are rejected"});
    v("max_height", max_height, {.unit = "px", .min = 3, .max = kMaxImageHeight, .doc = "buffers sized for frames up to this height"});
    v("half_window", half_window, {.unit = "bins", .min = 1, .max = kMaxHalfWindow, .doc = "W: SAD window is 2W+1 bins"});
    v("search", search, {.unit = "px", .min = 1, .max = kMaxSearch, .doc = "D: displacements -D..D around the search centre"});
    const int need_px = 2 * (half_window + search) + 2;
    v.check("max_width", max_width, max_width >= need_px, "at least 2 ($half_window + $search) + 2");
    v.check("max_height", max_height, max_height >= need_px, "at least 2 ($half_window + $search) + 2");
    v("subpixel", subpixel, {.doc = "sub-pixel interpolation of the SAD minimum"});
    v.choice("subpixel_method", subpixel_method,
             {{"parabola", SubpixelMethod::kParabola}, {"equiangular", SubpixelMethod::kEquiangular}},
             {.doc = "interpolation through the SAD minimum"});
    v.choice("gradient", gradient, {{"central_difference", GradientKind::kCentralDifference}, {"sobel", GradientKind::kSobel}},
             {.doc = "edge filter"});
    v.choice("fit", fit, {{"trimmed", LineFitKind::kTrimmed}, {"ols", LineFitKind::kOls}},
             {.doc = "line through the displacements: ols (the paper's) or trimmed (one outlier-rejection pass)"});
    v("refine_iterations", refine_iterations, {.min = 0, .max = 10, .doc = "Gauss-Newton refinement steps of the fitted line (0: the paper's method)"});
    v("horizon_max", horizon_max, {.unit = "frames", .min = 1, .max = kMaxHorizon, .doc = "N: longest time horizon"});
    v("adaptive_horizon", adaptive_horizon, {.doc = "false: always compare with the previous frame"});
    v("cross_axis_fraction", cross_axis_fraction, {.min = 0, .max = 1, .max_open = true, .doc = "cross-axis limit on the horizon, fraction of the other axis's extent; 0 disables (the paper's own-axis rule alone)"});
    v("cross_compensation_px", cross_compensation_px, {.unit = "px", .min = 0, .max = kMaxSearch, .doc = "edge strips subtracted for cross-axis motion (n = 1); 0 disables"});
    v.check("cross_compensation_px", cross_compensation_px, cross_compensation_px <= (max_width < max_height ? max_width : max_height) / 4,
            "at most min($max_width, $max_height) / 4");
    v("cross_compensation_min_px", cross_compensation_min_px, {.unit = "px", .min = 0, .max = 1000, .min_open = true, .max_open = true, .doc = "other-axis motion from which strips are subtracted"});
    v("band_compensation_fraction", band_compensation_fraction, {.min = 0, .max = 0.5, .max_open = true, .doc = "long-horizon band compensation, fraction of the other axis's extent; 0 disables"});
    v("band_compensation_min_px", band_compensation_min_px, {.unit = "px/frame", .min = 0, .max = 1000, .min_open = true, .max_open = true, .doc = "other-axis speed from which bands are kept"});
    v("baseline_m", baseline_m, {.unit = "m", .min = 0, .max = 10, .min_open = true, .max_open = true, .doc = "stereo baseline"});
    v("fov_x_rad", fov_x_rad, {.unit = "rad", .min = 0, .max = kPi, .min_open = true, .max_open = true, .doc = "field of view along image x"});
    v("fov_y_rad", fov_y_rad, {.unit = "rad", .min = 0, .max = kPi, .min_open = true, .max_open = true, .doc = "field of view along image y"});
    v("stereo", stereo, {.doc = "stereo height from the right image"});
    v("disparity_min_px", disparity_min_px, {.unit = "px", .min = -kMaxImageWidth / 2, .max = kMaxImageWidth / 2, .doc = "raw disparity search range (left x - right x), lower end"});
    v("disparity_max_px", disparity_max_px, {.unit = "px", .min = -kMaxImageWidth / 2, .max = kMaxImageWidth / 2, .doc = "raw disparity search range, upper end"});
    v.check("disparity_min_px", disparity_min_px, 2 * disparity_min_px >= -max_width && 2 * disparity_min_px <= max_width,
            "within +-$max_width / 2");
    v.check("disparity_max_px", disparity_max_px,
            disparity_max_px >= disparity_min_px + 2 && disparity_max_px <= disparity_min_px + kMaxDisparityRange - 1 &&
                2 * disparity_max_px <= max_width,
            "in [$disparity_min_px + 2, $disparity_min_px + 127] and at most $max_width / 2");
    // The fixed set of compared left bins must keep at least a third of the image.
    const int bins = (max_width - 2 + (disparity_min_px < 0 ? disparity_min_px : 0)) - (1 + (disparity_max_px > 0 ? disparity_max_px : 0)) + 1;
    v.check("disparity_max_px", disparity_max_px, !stereo || bins >= max_width / 3,
            "a range $disparity_min_px..$disparity_max_px leaving at least $max_width / 3 compared bins");
    v("disparity_offset_px", disparity_offset_px, {.unit = "px", .min = -kMaxImageWidth / 2.0, .max = kMaxImageWidth / 2.0, .min_open = true, .max_open = true, .doc = "subtracted from the raw disparity (unrectified boards)"});
    v.check("disparity_offset_px", disparity_offset_px, 2.0 * disparity_offset_px > -max_width && 2.0 * disparity_offset_px < max_width,
            "within +-$max_width / 2 (exclusive)");
    v("min_disparity_px", min_disparity_px, {.unit = "px", .min = 0, .max = kMaxImageWidth / 2.0, .min_open = true, .max_open = true, .doc = "corrected disparity below this: height invalid"});
    v.check("min_disparity_px", min_disparity_px, 2.0 * min_disparity_px < max_width, "below $max_width / 2");
    v.section("height_filter", height_filter);
    v("texture_ref", texture_ref, {.unit = "gray levels", .min = 0, .max = 1020, .min_open = true, .max_open = true, .doc = "mean |gradient| per pixel counted as full texture"});
    v("residual_ref_px", residual_ref_px, {.unit = "px", .min = 0, .max = 100, .min_open = true, .max_open = true, .doc = "line-fit RMS residual that halves quality"});
  }
};

// Smallest histogram (image width or height) that still leaves two matchable positions for the
// line fit: 2 * (half_window + search) + 2.
int min_histogram_length(const Config& config);

}  // namespace edgeflight::edgeflow
