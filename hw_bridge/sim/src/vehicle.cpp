#include "edgeflight/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "edgeflight/sim/renderer.hpp"

namespace edgeflight::sim {
namespace {

double wrap_pi(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

}  // namespace

Eigen::Vector3d body_rates_from_euler_rates(const Eigen::Vector3d& rpy_rad, const Eigen::Vector3d& rpy_rate_rad_s) {
  const double sr = std::sin(rpy_rad.x()), cr = std::cos(rpy_rad.x());
  const double sp = std::sin(rpy_rad.y()), cp = std::cos(rpy_rad.y());
  const double dr = rpy_rate_rad_s.x(), dp = rpy_rate_rad_s.y(), dy = rpy_rate_rad_s.z();
  return {dr - sp * dy, cr * dp + sr * cp * dy, -sr * dp + cr * cp * dy};
}

Vehicle::Vehicle(const VehicleConfig& config) : config_(config) {
  config_.validate();
  state_.p_W_m = Eigen::Vector3d(config_.initial_position_xy_m[0], config_.initial_position_xy_m[1], -config_.initial_height_m);
  state_.rpy_rad = Eigen::Vector3d(0.0, 0.0, config_.initial_yaw_rad);
  state_.thrust_n = config_.mass_kg * config_.gravity_m_s2;
  state_.on_ground = config_.initial_height_m <= 0.0;
}

void Vehicle::step(const AttitudeSetpoint& setpoint, const Eigen::Vector3d& wind_W_m_s, double dt_s) {
  const VehicleConfig& c = config_;
  VehicleState& s = state_;

  // Attitude inner loop (closed): second order on roll and pitch, first order on yaw rate.
  const double tilt = c.max_tilt_rad;
  const double roll_ref = std::clamp(setpoint.roll_rad, -tilt, tilt);
  const double pitch_ref = std::clamp(setpoint.pitch_rad, -tilt, tilt);
  const double yaw_rate_ref = std::clamp(setpoint.yaw_rate_rad_s, -c.max_yaw_rate_rad_s, c.max_yaw_rate_rad_s);
  const double wn = 2.0 * kPi * c.attitude_bandwidth_hz;
  const double roll_acc = wn * wn * (roll_ref - s.rpy_rad.x()) - 2.0 * c.attitude_damping * wn * s.rpy_rate_rad_s.x();
  const double pitch_acc = wn * wn * (pitch_ref - s.rpy_rad.y()) - 2.0 * c.attitude_damping * wn * s.rpy_rate_rad_s.y();
  s.rpy_rate_rad_s.x() += roll_acc * dt_s;
  s.rpy_rate_rad_s.y() += pitch_acc * dt_s;
  const double yaw_alpha = 1.0 - std::exp(-2.0 * kPi * c.yaw_rate_bandwidth_hz * dt_s);
  s.rpy_rate_rad_s.z() += yaw_alpha * (yaw_rate_ref - s.rpy_rate_rad_s.z());
  s.rpy_rad += s.rpy_rate_rad_s * dt_s;
  s.rpy_rad.z() = wrap_pi(s.rpy_rad.z());
  s.w_B_rad_s = body_rates_from_euler_rates(s.rpy_rad, s.rpy_rate_rad_s);

  // Height hold: PD on height with gravity and tilt feed-forward, then thrust saturation.
  const double m = c.mass_kg;
  const double g = c.gravity_m_s2;
  const double wh = 2.0 * kPi * c.height_bandwidth_hz;
  const double height = -s.p_W_m.z();
  const double climb = -s.v_W_m_s.z();
  const double climb_acc_ref = wh * wh * (setpoint.height_ref_m - height) - 2.0 * c.height_damping * wh * climb;
  const double tilt_cos = std::max(0.2, std::cos(s.rpy_rad.x()) * std::cos(s.rpy_rad.y()));
  s.thrust_n = std::clamp(m * (g + climb_acc_ref) / tilt_cos, 0.0, c.max_thrust_to_weight * m * g);

  // Translation: thrust along -z_B, gravity along +z_W, linear drag on the air-relative velocity.
  const Eigen::Matrix3d R_WB = rotation_from_rpy(s.rpy_rad);
  const Eigen::Vector3d v_air_W = s.v_W_m_s - wind_W_m_s;
  Eigen::Vector3d force_W = R_WB * Eigen::Vector3d(0.0, 0.0, -s.thrust_n);
  force_W.z() += m * g;
  force_W.x() -= c.drag_xy_n_s_m * v_air_W.x();
  force_W.y() -= c.drag_xy_n_s_m * v_air_W.y();
  force_W.z() -= c.drag_z_n_s_m * v_air_W.z();
  s.a_W_m_s2 = force_W / m;
  s.v_W_m_s += s.a_W_m_s2 * dt_s;
  s.p_W_m += s.v_W_m_s * dt_s;

  // Solid ground: no sinking in and no sliding while pressed onto it.
  s.on_ground = false;
  if (s.p_W_m.z() >= 0.0 && s.v_W_m_s.z() >= 0.0) {
    s.p_W_m.z() = 0.0;
    s.v_W_m_s.setZero();
    s.a_W_m_s2.setZero();
    s.on_ground = true;
    ++ground_contacts_;
  }
}

}  // namespace edgeflight::sim
