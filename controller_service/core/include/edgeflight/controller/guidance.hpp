#pragma once
// Guidance: horizontal PI velocity controller -> roll / pitch set-points.
//   a_cmd = kp (v_ref - v) + I,   I += ki (v_ref - v) dt   (per body axis x, y)
//   small-angle thrust tilt: a_x = -g tan(pitch), a_y = g tan(roll)
//   => pitch = -atan(a_x / g), roll = atan(a_y / g), each clamped to +-max_tilt.
// Anti-windup: the integrator is clamped to +-max_integral and frozen while the output saturates
// in the direction the error pushes (conditional integration), so it never charges against a limit.

#include <Eigen/Core>

#include "edgeflight/controller/config.hpp"

namespace edgeflight::controller {

class Guidance {
 public:
  struct Output {
    double roll_rad = 0.0;
    double pitch_rad = 0.0;
    Eigen::Vector2d a_cmd_B_m_s2 = Eigen::Vector2d::Zero();  // after saturation
    bool saturated_x = false;
    bool saturated_y = false;
  };

  explicit Guidance(const GuidanceConfig& config);  // validates
  void reset();
  // dt_s <= 0 or non-finite inputs: no integration, last output returned.
  Output update(const Eigen::Vector2d& v_ref_B_m_s, const Eigen::Vector2d& v_B_m_s, double dt_s);
  const Eigen::Vector2d& integral_m_s2() const { return integral_; }
  double max_accel_m_s2() const { return max_accel_; }

 private:
  GuidanceConfig config_;
  double max_accel_ = 0.0;
  Eigen::Vector2d integral_ = Eigen::Vector2d::Zero();
  Output last_;
};

}  // namespace edgeflight::controller
