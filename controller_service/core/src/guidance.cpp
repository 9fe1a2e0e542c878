#include "edgeflight/controller/guidance.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::controller {

Guidance::Guidance(const GuidanceConfig& config) : config_(config) {
  config_.validate();
  max_accel_ = config_.gravity_m_s2 * std::tan(config_.max_tilt_rad);
}

void Guidance::reset() {
  integral_.setZero();
  last_ = Output{};
}

Guidance::Output Guidance::update(const Eigen::Vector2d& v_ref_B_m_s, const Eigen::Vector2d& v_B_m_s, double dt_s) {
  if (!v_ref_B_m_s.allFinite() || !v_B_m_s.allFinite() || !std::isfinite(dt_s) || dt_s < 0.0) return last_;
  Output out;
  for (int i = 0; i < 2; ++i) {
    const double ref = std::clamp(v_ref_B_m_s[i], -config_.max_speed_m_s, config_.max_speed_m_s);
    const double err = ref - v_B_m_s[i];
    const double unsat = config_.kp_per_s * err + integral_[i];
    const double a = std::clamp(unsat, -max_accel_, max_accel_);
    const bool saturated = a != unsat;
    const bool pushes_into_limit = saturated && (err > 0.0) == (unsat > 0.0);
    if (!pushes_into_limit) {
      integral_[i] = std::clamp(integral_[i] + config_.ki_per_s2 * err * dt_s, -config_.max_integral_m_s2,
                                config_.max_integral_m_s2);
    }
    out.a_cmd_B_m_s2[i] = a;
    (i == 0 ? out.saturated_x : out.saturated_y) = saturated;
  }
  const double g = config_.gravity_m_s2;
  out.pitch_rad = std::clamp(-std::atan(out.a_cmd_B_m_s2.x() / g), -config_.max_tilt_rad, config_.max_tilt_rad);
  out.roll_rad = std::clamp(std::atan(out.a_cmd_B_m_s2.y() / g), -config_.max_tilt_rad, config_.max_tilt_rad);
  last_ = out;
  return out;
}

}  // namespace edgeflight::controller
