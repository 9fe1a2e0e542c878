#pragma once
// Configuration of the controller core. Defaults live here and only here (in-class initialisers);
// YAML files (keys "controller.<section>.<field>", see node/config_keys) only override them.
// Every validate() throws std::invalid_argument naming the key, the bad value and the allowed range.

#include <cstdint>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/geometry/gyro_integrator.hpp"

namespace edgeflight::controller {

using geometry::kPi;

struct EstimatorConfig {
  float min_quality = 0.2f;         // per-axis EdgeFlow quality below this: axis not measured
  double min_height_m = 0.1;        // stereo height outside [min, max]: treated as invalid
  double max_height_m = 10.0;
  double height_hold_s = 0.5;       // last valid stereo height reused this long, then the set-point height
  double max_flow_px = 30.0;        // |flow| per frame above this is not a measurement (matching failed)
  double max_dt_s = 0.5;            // per-frame interval outside (0, max]: frame rejected
  // Calibration factors on the flow velocity per image axis (like PX4's SENS_FLOW_SCALE). 1 = the
  // paper's V = h tan(p FOV / w) / dt as is; on an ideal pinhole camera that reads low by
  // fx FOV / w (0.915 along x, 0.951 along y at 128x96, 57.4 x 44.5 deg), see README.
  double flow_scale_x = 1.0;
  double flow_scale_y = 1.0;
  // Per-axis Kalman filter on velocity: v_k+1 = v_k + (a_model - drag v_k) dt.
  bool use_tilt_model = true;       // a_model from the tilt set-point (a_x = -g tan(pitch), a_y = g tan(roll))
  double drag_per_s = 0.0;          // linear drag of the model [1/s]
  double accel_std_m_s2 = 1.5;      // model error (process noise) [m/s^2]
  double meas_std_m_s = 0.05;       // flow velocity noise at quality 1 (scaled by 1/quality) [m/s]
  double innovation_gate_sigma = 5.0;  // innovations beyond this many sigma are rejected ...
  int max_consecutive_rejections = 5;  // ... unless this many in a row: then the filter re-initialises
  bool estimate_vertical = true;    // v_z from divergence (v_z_C = Z * div / dt)
  double max_prediction_s = 0.5;    // an axis predicted this long without a measurement: estimate invalid

  void validate() const;
};

struct GuidanceConfig {
  double kp_per_s = 3.0;            // a_cmd = kp (v_ref - v) + ki * integral [m/s^2 per m/s]
  double ki_per_s2 = 1.0;
  double max_integral_m_s2 = 2.0;   // integrator clamp
  double max_tilt_rad = 20.0 * kPi / 180.0;  // per axis
  double max_speed_m_s = 1.0;       // references are clamped per horizontal axis
  double max_climb_rate_m_s = 0.5;  // |v_ref z| clamp (moves the height reference)
  double gravity_m_s2 = 9.81;
  double hover_height_m = 1.0;      // height reference after ARM
  double min_height_ref_m = 0.3;    // height reference range in flight modes
  double max_height_ref_m = 3.0;

  void validate() const;
};

struct ModeConfig {
  double flow_timeout_s = 0.5;      // no flow for longer -> FAILSAFE (FLOW_STALE)
  double imu_timeout_s = 0.25;      // no IMU for longer -> FAILSAFE (IMU_STALE)
  double low_quality_timeout_s = 1.0;   // no usable flow measurement for longer (flight modes) -> FAILSAFE
  double height_invalid_timeout_s = 2.0;  // no valid stereo height for longer (flight modes) -> FAILSAFE
  double engage_grace_s = 1.0;      // after ENGAGE without a reference: zero velocity this long, then HOVER
  bool resume_on_reference = false; // fresh reference after a link-loss HOVER re-engages VELOCITY
  double max_reference_ttl_s = 5.0; // longer TTLs are shortened to this
  double command_max_age_s = 2.0;   // older commands (sender stamp vs receiver clock) are rejected
  bool require_healthy_to_arm = true;  // ARM only with fresh flow and IMU
  double land_rate_m_s = 0.3;       // LAND: height reference descends at this rate
  double failsafe_descent_rate_m_s = 0.3;
  // Touchdown (automatic DISARMED from LANDING / FAILSAFE) needs, for touchdown_confirm_s without
  // a break: the height reference at 0 for land_settle_s (thrust commanded to idle), a stereo
  // height below land_disarm_height_m during the descent with no credible one above it since, and
  // no vertical motion (|v_z| at most touchdown_max_vz_m_s while the estimate is valid).
  double land_disarm_height_m = 0.25;
  double touchdown_confirm_s = 1.0;
  double touchdown_max_vz_m_s = 0.15;
  double land_settle_s = 1.0;       // height reference at 0 this long: idle (and DISARM is accepted)
  // Ground link: no accepted reference or command from the control holder this long while flying
  // -> LANDING (reason LINK_LOST); ARMED on the ground -> DISARMED. The reference TTL hovers first.
  double link_loss_land_s = 10.0;
  double max_future_stamp_s = 0.5;  // references stamped further ahead of the receiver clock are refused
  // FAILSAFE -> HOVER without landing: every input healthy for recovery_healthy_s while a fresh
  // stereo height says the vehicle is above land_disarm_height_m.
  bool recover_in_air = true;
  double recovery_healthy_s = 1.0;

  void validate() const;
};

struct ControllerConfig {
  geometry::CameraConfig camera;
  geometry::GyroConfig gyro;
  EstimatorConfig estimator;
  GuidanceConfig guidance;
  ModeConfig modes;

  void validate() const;  // all sections plus cross-field checks
};

}  // namespace edgeflight::controller
