#include "edgeflight/edgeflow/height_filter.hpp"

#include <cmath>

namespace edgeflight::edgeflow {

HeightEstimate HeightFilter::estimate(double bf_px_m) const {
  HeightEstimate e;
  if (!initialised_) return e;
  const double sd = std::sqrt(p_);
  e.disparity_px = d_;
  e.disparity_std_px = sd;
  e.height_m = bf_px_m / d_;
  e.height_std_m = e.height_m * sd / d_;  // first order: dh/dd = -h/d
  e.valid = sd / d_ <= config_.max_rel_std;
  return e;
}

HeightEstimate HeightFilter::update(double t_s, bool have_measurement, double measured_disparity_px,
                                    double bf_px_m) {
  const bool usable = have_measurement && std::isfinite(measured_disparity_px) && measured_disparity_px > 0.0;
  const double r = config_.disparity_std_px * config_.disparity_std_px;
  if (!initialised_) {
    if (!usable) return {};
    initialised_ = true;
    d_ = measured_disparity_px;
    p_ = r;
    t_s_ = t_s;
    rejections_ = 0;
    HeightEstimate e = estimate(bf_px_m);
    e.measured = true;
    e.valid = true;
    return e;
  }
  const double dt = t_s > t_s_ ? t_s - t_s_ : 0.0;
  t_s_ = t_s > t_s_ ? t_s : t_s_;
  const double q = config_.height_rate_std_per_sqrt_s * d_;
  p_ += q * q * dt;
  bool measured = false, rejected = false;
  if (usable) {
    const double innovation = measured_disparity_px - d_;
    const double s = p_ + r;
    if (innovation * innovation <= config_.gate_sigma * config_.gate_sigma * s) {
      const double k = p_ / s;
      d_ += k * innovation;
      p_ *= 1.0 - k;
      rejections_ = 0;
      measured = true;
    } else if (++rejections_ >= config_.max_rejections) {
      d_ = measured_disparity_px;  // the height really changed (or the old estimate was wrong)
      p_ = r;
      rejections_ = 0;
      measured = true;
    } else {
      rejected = true;
    }
  }
  HeightEstimate e = estimate(bf_px_m);
  e.measured = measured;
  e.rejected = rejected;
  e.valid = e.valid || measured;  // a measurement is as valid as the raw height was; holds must be certain
  return e;
}

}  // namespace edgeflight::edgeflow
