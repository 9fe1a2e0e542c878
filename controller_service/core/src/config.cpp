#include "edgeflight/controller/config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace edgeflight::controller {
namespace {

// Keys are the YAML keys, so the message points at the line to fix.
template <typename T>
void require(const char* key, T value, T lo, T hi) {
  bool ok = value >= lo && value <= hi;
  if constexpr (std::is_floating_point_v<T>) ok = ok && std::isfinite(value);
  if (!ok) {
    std::ostringstream os;
    os << "controller." << key << ": value " << value << " outside allowed range [" << lo << ", " << hi << "]";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

void EstimatorConfig::validate() const {
  require("estimator.min_quality", min_quality, 0.f, 1.f);
  require("estimator.min_height_m", min_height_m, 0.01, 100.0);
  require("estimator.max_height_m", max_height_m, min_height_m, 1000.0);
  require("estimator.height_hold_s", height_hold_s, 0.0, 10.0);
  require("estimator.max_flow_px", max_flow_px, 0.1, 1000.0);
  require("estimator.max_dt_s", max_dt_s, 1e-3, 5.0);
  require("estimator.flow_scale_x", flow_scale_x, 0.5, 2.0);
  require("estimator.flow_scale_y", flow_scale_y, 0.5, 2.0);
  require("estimator.drag_per_s", drag_per_s, 0.0, 10.0);
  require("estimator.accel_std_m_s2", accel_std_m_s2, 1e-3, 100.0);
  require("estimator.meas_std_m_s", meas_std_m_s, 1e-4, 10.0);
  require("estimator.innovation_gate_sigma", innovation_gate_sigma, 1.0, 1000.0);
  require("estimator.max_consecutive_rejections", max_consecutive_rejections, 1, 1000);
  require("estimator.max_prediction_s", max_prediction_s, 0.01, 10.0);
}

void GuidanceConfig::validate() const {
  require("guidance.kp_per_s", kp_per_s, 0.0, 50.0);
  require("guidance.ki_per_s2", ki_per_s2, 0.0, 50.0);
  require("guidance.max_integral_m_s2", max_integral_m_s2, 0.0, 20.0);
  require("guidance.max_tilt_rad", max_tilt_rad, 0.01, 0.8);
  require("guidance.max_speed_m_s", max_speed_m_s, 0.0, 10.0);
  require("guidance.max_climb_rate_m_s", max_climb_rate_m_s, 0.0, 5.0);
  require("guidance.gravity_m_s2", gravity_m_s2, 1.0, 20.0);
  require("guidance.min_height_ref_m", min_height_ref_m, 0.0, 100.0);
  require("guidance.max_height_ref_m", max_height_ref_m, min_height_ref_m, 100.0);
  require("guidance.hover_height_m", hover_height_m, min_height_ref_m, max_height_ref_m);
}

void ModeConfig::validate() const {
  require("modes.flow_timeout_s", flow_timeout_s, 0.01, 10.0);
  require("modes.imu_timeout_s", imu_timeout_s, 0.001, 10.0);
  require("modes.low_quality_timeout_s", low_quality_timeout_s, 0.01, 60.0);
  require("modes.height_invalid_timeout_s", height_invalid_timeout_s, 0.01, 60.0);
  require("modes.engage_grace_s", engage_grace_s, 0.0, 10.0);
  require("modes.max_reference_ttl_s", max_reference_ttl_s, 0.01, 60.0);
  require("modes.command_max_age_s", command_max_age_s, 0.01, 60.0);
  require("modes.land_rate_m_s", land_rate_m_s, 0.01, 5.0);
  require("modes.failsafe_descent_rate_m_s", failsafe_descent_rate_m_s, 0.01, 5.0);
  require("modes.land_disarm_height_m", land_disarm_height_m, 0.0, 5.0);
  require("modes.land_settle_s", land_settle_s, 0.0, 60.0);
  require("modes.touchdown_confirm_s", touchdown_confirm_s, 0.1, 10.0);
  require("modes.touchdown_max_vz_m_s", touchdown_max_vz_m_s, 0.01, 1.0);
  require("modes.link_loss_land_s", link_loss_land_s, 0.1, 600.0);
  require("modes.max_future_stamp_s", max_future_stamp_s, 0.0, 10.0);
  require("modes.recovery_healthy_s", recovery_healthy_s, 0.0, 60.0);
}

void ControllerConfig::validate() const {
  camera.validate();
  gyro.validate();
  estimator.validate();
  guidance.validate();
  modes.validate();
  // A gap the integrator tolerates longer than the IMU time-out would never be seen.
  require("gyro.max_gap_s", gyro.max_gap_s, 1e-4, modes.imu_timeout_s);
}

}  // namespace edgeflight::controller
