// EdgeFlow configuration: every tunable of the core, with its default (in-class initialiser).
// Checked once, in the EdgeFlow constructor (Config::validate); never per frame.
#pragma once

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

  // Adaptive time horizon (ring of the last horizon_max histograms).
  int horizon_max = 10;  // N
  bool adaptive_horizon = true;  // false: always compare with the previous frame
  // Cross-axis limit: the x histogram sums rows, so motion along y replaces rows and decorrelates
  // it. Axis a's horizon n is limited so that the OTHER axis's accumulated shift |p_b|*n stays
  // within cross_axis_fraction * (extent of the image along b). See README / horizon.hpp.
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
  // 0 disables (then the cross-axis limit applies as described above).
  float band_compensation_fraction = 0.25f;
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

  // Quality scales (see quality.hpp for the formula).
  float texture_ref = 4.0f;       // mean |gradient| per pixel [gray levels] counted as full texture
  float residual_ref_px = 0.5f;   // line-fit RMS residual [px over the horizon] that halves quality

  // Throws std::invalid_argument naming the key, the bad value and the allowed range.
  void validate() const;
};

// Smallest histogram (image width or height) that still leaves two matchable positions for the
// line fit: 2 * (half_window + search) + 2.
int min_histogram_length(const Config& config);

}  // namespace edgeflight::edgeflow
