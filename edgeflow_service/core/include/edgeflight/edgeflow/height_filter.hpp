// Stereo height over time: a 1-D Kalman filter on the corrected disparity (inverse depth times
// B*f) instead of the raw per-frame value.
//
// Why on disparity: the match error is roughly constant in pixels of disparity, while the height
// it gives is B*f/d, so a disparity near the floor (0.25 px) turns an ordinary match error into
// an enormous height. In disparity the measurement noise is additive and the outlier obvious.
//
// Model (no parameter fitted to a take; each is a physical statement):
//   process:  ln(h) is a random walk, std height_rate_std_per_sqrt_s per sqrt(second): the
//             relative height change of a small vehicle near the floor. In disparity:
//             P += (height_rate_std_per_sqrt_s * d)^2 * dt.
//   measure:  z = d + v, v ~ N(0, disparity_std_px^2): histogram SAD matching to a fraction of a
//             pixel after sub-pixel interpolation.
//   gate:     a measurement more than gate_sigma standard deviations of the innovation away is
//             rejected (one bad match moves nothing); after max_rejections in a row the filter
//             re-starts on the measurement (the height really changed, or the old one was wrong).
//   hold:     without an accepted measurement only the prediction runs: the height stays, its
//             variance grows; a held height is valid while std(h)/h stays at most max_rel_std
//             (a measured one always is); the height stays finite either way.
// update() is allocation-free and O(1).
#pragma once

#include <cstdint>

#include "edgeflight/config/param.hpp"

namespace edgeflight::edgeflow {

struct HeightFilterConfig {
  bool enabled = true;                     // false: the raw per-frame height, as the paper
  double height_rate_std_per_sqrt_s = 0.5; // random-walk std of ln(height) [1/sqrt(s)]
  double disparity_std_px = 0.5;           // stereo match noise [px of disparity]
  double gate_sigma = 3.0;                 // innovation gate [std]
  int max_rejections = 5;                  // consecutive rejections before re-starting
  double max_rel_std = 0.25;               // held estimate valid while std(h)/h stays at most this

  bool operator==(const HeightFilterConfig&) const = default;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled, {.doc = "filter the stereo height over time (false: raw per-frame height)"});
    v("height_rate_std_per_sqrt_s", height_rate_std_per_sqrt_s, {.unit = "1/sqrt(s)", .min = 0, .max = 100, .min_open = true, .doc = "random-walk std of ln(height): how fast the height may change"});
    v("disparity_std_px", disparity_std_px, {.unit = "px", .min = 0, .max = 100, .min_open = true, .doc = "stereo match noise in disparity"});
    v("gate_sigma", gate_sigma, {.unit = "std", .min = 0, .max = 100, .min_open = true, .doc = "measurements further from the prediction are rejected"});
    v("max_rejections", max_rejections, {.min = 1, .max = 1000, .doc = "consecutive rejections after which the filter re-starts on the measurement"});
    v("max_rel_std", max_rel_std, {.min = 0, .max = 10, .min_open = true, .doc = "a held height stays valid while std(h)/h is below this"});
  }
};

struct HeightEstimate {
  bool valid = false;      // measured this frame, or held and still certain (std/h <= max_rel_std)
  bool measured = false;   // this frame's measurement was used (accepted or re-started on)
  bool rejected = false;   // this frame had a measurement and the gate refused it
  double height_m = 0.0;   // B*f/d of the filtered disparity (finite once initialised)
  double height_std_m = 0.0;
  double disparity_px = 0.0;  // filtered, corrected
  double disparity_std_px = 0.0;
};

class HeightFilter {
 public:
  explicit HeightFilter(const HeightFilterConfig& config = {}) : config_(config) {}

  void reset() { *this = HeightFilter(config_); }

  // One frame at t_s. have_measurement: this frame's stereo matched with corrected disparity
  // measured_disparity_px (> 0). bf_px_m = baseline * focal length.
  HeightEstimate update(double t_s, bool have_measurement, double measured_disparity_px, double bf_px_m);

  bool initialised() const { return initialised_; }

 private:
  HeightEstimate estimate(double bf_px_m) const;

  HeightFilterConfig config_;
  bool initialised_ = false;
  double d_ = 0.0;   // disparity [px]
  double p_ = 0.0;   // its variance [px^2]
  double t_s_ = 0.0;
  int rejections_ = 0;
};

}  // namespace edgeflight::edgeflow
