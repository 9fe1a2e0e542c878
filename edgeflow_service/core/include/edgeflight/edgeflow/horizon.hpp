// Adaptive time horizon (paper Sec. II-B, eq. 1) with a cross-axis limit.
//
// Own-axis rule (paper): n = min(ceil(1/|p_{t-1}|), N) so the compared shift is ~1 px or more,
// which gives sub-pixel resolution 1/n. If the previous flow is invalid: n = 1.
// Cross-axis rule (ours): the x histogram sums image rows, so motion along y by k px replaces k of
// the H rows and decorrelates the x histograms (and vice versa). We require the OTHER axis's
// accumulated shift over the horizon to stay a small fraction of that axis's extent:
//   |p_other| * n <= cross_axis_fraction * extent_other   ->  n <= floor(frac*extent / |p_other|)
// (only when the other axis's previous flow is valid; cross_axis_fraction = 0 turns the limit
// off). Finally 1 <= n <= available.
// When this leaves n = 1 and the other axis moved >= cross_compensation_min_px, EdgeFlow also
// removes the rows/columns that entered/left the view (cross-axis compensation, compensation.hpp).
// (Forcing n = 1 whenever compensation is possible was tried and measured worse: at slow
// own-axis speeds the sub-pixel resolution of a longer horizon matters more.)
#pragma once

namespace edgeflight::edgeflow {

struct HorizonInput {
  bool own_valid = false;
  float own_flow_px = 0.f;    // previous per-frame flow on this axis
  bool other_valid = false;
  float other_flow_px = 0.f;  // previous per-frame flow on the other axis
  int other_extent_px = 0;    // image size along the other axis (rows for the x histogram)
  float cross_axis_fraction = 0.05f;
  int horizon_max = 10;       // N
  int available = 0;          // earlier frames in the ring
};

int choose_horizon(const HorizonInput& in);

}  // namespace edgeflight::edgeflow
