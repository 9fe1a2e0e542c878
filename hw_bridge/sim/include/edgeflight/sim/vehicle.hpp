#pragma once
// Pocket-drone translational rigid body with a closed attitude inner loop.
//
// Inputs per step: the active attitude set-point (already chosen by the caller, see
// Simulator), the wind velocity in W, the step length.
// Model: roll and pitch follow their (clamped) references as a second-order system
// (natural frequency attitude_bandwidth_hz, damping attitude_damping); the yaw rate follows its
// reference as a first-order lag; a PD height controller with gravity and tilt feed-forward sets
// the collective thrust (saturated to [0, max_thrust_to_weight * m g]); forces are thrust along
// -z_B, gravity along +z_W and linear drag on the air-relative velocity. Semi-implicit Euler.
// The ground plane z_W = 0 is solid: the body cannot go below it.

#include <cstdint>

#include <Eigen/Core>

#include "edgeflight/sim/config.hpp"
#include "edgeflight/sim/types.hpp"

namespace edgeflight::sim {

struct VehicleState {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W_m_s2 = Eigen::Vector3d::Zero();    // acceleration of the last step
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();      // ZYX roll, pitch, yaw
  Eigen::Vector3d rpy_rate_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_B_rad_s = Eigen::Vector3d::Zero();    // body rates from the Euler rates
  double thrust_n = 0.0;
  bool on_ground = false;
};

class Vehicle {
 public:
  explicit Vehicle(const VehicleConfig& config);  // validates; starts hovering at rest

  void step(const AttitudeSetpoint& setpoint, const Eigen::Vector3d& wind_W_m_s, double dt_s);

  const VehicleState& state() const { return state_; }
  void set_state(const VehicleState& state) { state_ = state; }
  const VehicleConfig& config() const { return config_; }
  std::uint64_t ground_contacts() const { return ground_contacts_; }

 private:
  VehicleConfig config_;
  VehicleState state_;
  std::uint64_t ground_contacts_ = 0;
};

// Body rates from ZYX Euler angles and their rates.
Eigen::Vector3d body_rates_from_euler_rates(const Eigen::Vector3d& rpy_rad, const Eigen::Vector3d& rpy_rate_rad_s);

}  // namespace edgeflight::sim
