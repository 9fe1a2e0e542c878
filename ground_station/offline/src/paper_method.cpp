#include "edgeflight/offline/paper_method.hpp"

namespace edgeflight::offline {

edgeflow::Config paper_method_config(const edgeflow::Config& board) {
  edgeflow::Config c = board;
  // Sec. II-A: "the gradient of the image ... using a Sobel filter".
  c.gradient = edgeflow::GradientKind::kSobel;
  // Sec. II-A, Fig. 2(b): "a window size of 18 pixels and a maximum search distance of 10 pixels
  // in both ways" (2W + 1 = 19 bins is the nearest odd window).
  c.half_window = 9;
  c.search = 10;
  // Sec. II-B: "only integer flows can be considered"; sub-pixel resolution comes from the time
  // horizon, not from interpolating the SAD minimum.
  c.subpixel = false;
  // Sec. II-A: "The displacement can be fitted to a linear model with least-square line fitting."
  // One plain fit, no outlier rejection, no refinement on the histograms afterwards.
  c.fit = edgeflow::LineFitKind::kOls;
  c.refine_iterations = 0;
  // Sec. II-B, eq. (1): n = min(1/|p_{t-1}|, N) from each axis's own previous flow, N = 10; no
  // limit from the other axis's motion (cross_axis_fraction 0 disables it).
  c.adaptive_horizon = true;
  c.horizon_max = 10;
  c.cross_axis_fraction = 0.f;
  // Sec. II: the two compared histograms are matched as they are; nothing is subtracted for the
  // rows (columns) that the other axis's motion moved into or out of the view.
  c.cross_compensation_px = 0;
  c.band_compensation_fraction = 0.f;
  // Sec. II-C: height from the left and right edge histograms of the same frame (global SAD
  // matching), per frame, with no filtering over time.
  c.height_filter.enabled = false;
  return c;
}

}  // namespace edgeflight::offline
