#pragma once
// Configuration of the controller core. Defaults live here and only here (in-class initialisers);
// Each struct declares its keys once in visit() (name, unit, range, doc; see
// edgeflight/config/param.hpp); controller_service reads them under "controller.<section>.<key>".
// Every validate() throws config::ConfigError naming the key, the bad value and the allowed range.

#include <cstdint>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/config/param.hpp"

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
  // Flow velocity noise at quality 1 (scaled by 1/quality) [m/s]. 0.08: the raw per-frame error
  // the simulator's measured sensor model gives (RMS 0.08-0.09 m/s; frames captured off their
  // stamps), and on the real takes no take or axis filters worse with it than with 0.05.
  double meas_std_m_s = 0.08;
  double innovation_gate_sigma = 5.0;  // innovations beyond this many sigma are rejected ...
  int max_consecutive_rejections = 5;  // ... unless this many in a row: then the filter re-initialises
  bool estimate_vertical = true;    // v_z from divergence (v_z_C = Z * div / dt)
  // false: the gyro's rotation is not subtracted from the flow (the lever-arm term and the
  // rotation's validity check still use the gyro); only for showing what de-rotation is worth
  // (closed_loop_realism_test).
  bool derotate = true;
  double max_prediction_s = 0.5;    // an axis predicted this long without a measurement: estimate invalid

  template <class V>
  void visit(V& v) {
    v("min_quality", min_quality, {.min = 0, .max = 1, .doc = "per-axis EdgeFlow quality below this: axis not measured"});
    v("min_height_m", min_height_m, {.unit = "m", .min = 0.01, .max = 100.0, .doc = "stereo height below this: invalid"});
    v("max_height_m", max_height_m, {.unit = "m", .min = 0.01, .max = 1000.0, .doc = "stereo height above this: invalid"});
    v.check("max_height_m", max_height_m, max_height_m >= min_height_m, "at least $min_height_m");
    v("height_hold_s", height_hold_s, {.unit = "s", .min = 0.0, .max = 10.0, .doc = "last valid stereo height reused this long"});
    v("max_flow_px", max_flow_px, {.unit = "px/frame", .min = 0.1, .max = 1000.0, .doc = "larger |flow| is not a measurement"});
    v("max_dt_s", max_dt_s, {.unit = "s", .min = 1e-3, .max = 5.0, .doc = "frame interval outside (0, max]: frame rejected"});
    v("flow_scale_x", flow_scale_x, {.min = 0.5, .max = 2.0, .doc = "calibration factor on the flow velocity along image x"});
    v("flow_scale_y", flow_scale_y, {.min = 0.5, .max = 2.0, .doc = "calibration factor on the flow velocity along image y"});
    v("use_tilt_model", use_tilt_model, {.doc = "filter model acceleration from the tilt set-point"});
    v("drag_per_s", drag_per_s, {.unit = "1/s", .min = 0.0, .max = 10.0, .doc = "linear drag of the filter model"});
    v("accel_std_m_s2", accel_std_m_s2, {.unit = "m/s^2", .min = 1e-3, .max = 100.0, .doc = "model error (process noise)"});
    v("meas_std_m_s", meas_std_m_s, {.unit = "m/s", .min = 1e-4, .max = 10.0, .doc = "flow velocity noise at quality 1"});
    v("innovation_gate_sigma", innovation_gate_sigma, {.min = 1.0, .max = 1000.0, .doc = "innovations beyond this many sigma are rejected"});
    v("max_consecutive_rejections", max_consecutive_rejections, {.min = 1, .max = 1000, .doc = "this many rejections in a row re-initialise the filter"});
    v("estimate_vertical", estimate_vertical, {.doc = "v_z from divergence"});
    v("derotate", derotate, {.doc = "subtract the rotation that came with the flow (false: rotation stays in)"});
    v("max_prediction_s", max_prediction_s, {.unit = "s", .min = 0.01, .max = 10.0, .doc = "axis predicted this long without a measurement: invalid"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const EstimatorConfig&) const = default;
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

  template <class V>
  void visit(V& v) {
    v("kp_per_s", kp_per_s, {.unit = "1/s", .min = 0.0, .max = 50.0, .doc = "proportional gain, a_cmd per m/s of velocity error"});
    v("ki_per_s2", ki_per_s2, {.unit = "1/s^2", .min = 0.0, .max = 50.0, .doc = "integral gain"});
    v("max_integral_m_s2", max_integral_m_s2, {.unit = "m/s^2", .min = 0.0, .max = 20.0, .doc = "integrator clamp"});
    v("max_tilt_rad", max_tilt_rad, {.unit = "rad", .min = 0.01, .max = 0.8, .doc = "tilt set-point limit per axis"});
    v("max_speed_m_s", max_speed_m_s, {.unit = "m/s", .min = 0.0, .max = 10.0, .doc = "references clamped per horizontal axis"});
    v("max_climb_rate_m_s", max_climb_rate_m_s, {.unit = "m/s", .min = 0.0, .max = 5.0, .doc = "|v_ref z| clamp"});
    v("gravity_m_s2", gravity_m_s2, {.unit = "m/s^2", .min = 1.0, .max = 20.0, .doc = "gravity"});
    v("hover_height_m", hover_height_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "height reference after ARM"});
    v("min_height_ref_m", min_height_ref_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "lowest height reference in flight modes"});
    v("max_height_ref_m", max_height_ref_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "highest height reference in flight modes"});
    v.check("max_height_ref_m", max_height_ref_m, max_height_ref_m >= min_height_ref_m, "at least $min_height_ref_m");
    v.check("hover_height_m", hover_height_m, hover_height_m >= min_height_ref_m && hover_height_m <= max_height_ref_m,
            "within [$min_height_ref_m, $max_height_ref_m]");
  }
  void validate() const { config::validate(*this); }
  bool operator==(const GuidanceConfig&) const = default;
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

  template <class V>
  void visit(V& v) {
    v("flow_timeout_s", flow_timeout_s, {.unit = "s", .min = 0.01, .max = 10.0, .doc = "no flow for longer: FAILSAFE (FLOW_STALE)"});
    v("imu_timeout_s", imu_timeout_s, {.unit = "s", .min = 0.001, .max = 10.0, .doc = "no IMU for longer: FAILSAFE (IMU_STALE)"});
    v("low_quality_timeout_s", low_quality_timeout_s, {.unit = "s", .min = 0.01, .max = 60.0, .doc = "no usable flow for longer (flight modes): FAILSAFE"});
    v("height_invalid_timeout_s", height_invalid_timeout_s, {.unit = "s", .min = 0.01, .max = 60.0, .doc = "no valid stereo height for longer (flight modes): FAILSAFE"});
    v("engage_grace_s", engage_grace_s, {.unit = "s", .min = 0.0, .max = 10.0, .doc = "after ENGAGE without a reference: zero velocity this long, then HOVER"});
    v("resume_on_reference", resume_on_reference, {.doc = "a fresh reference after a link-loss HOVER re-engages VELOCITY"});
    v("max_reference_ttl_s", max_reference_ttl_s, {.unit = "s", .min = 0.01, .max = 60.0, .doc = "longer reference TTLs are shortened to this"});
    v("command_max_age_s", command_max_age_s, {.unit = "s", .min = 0.01, .max = 60.0, .doc = "older commands are rejected"});
    v("require_healthy_to_arm", require_healthy_to_arm, {.doc = "ARM only with fresh flow and IMU"});
    v("land_rate_m_s", land_rate_m_s, {.unit = "m/s", .min = 0.01, .max = 5.0, .doc = "LAND: height reference descent rate"});
    v("failsafe_descent_rate_m_s", failsafe_descent_rate_m_s, {.unit = "m/s", .min = 0.01, .max = 5.0, .doc = "FAILSAFE: height reference descent rate"});
    v("land_disarm_height_m", land_disarm_height_m, {.unit = "m", .min = 0.0, .max = 5.0, .doc = "touchdown needs a stereo height below this during the descent"});
    v("touchdown_confirm_s", touchdown_confirm_s, {.unit = "s", .min = 0.1, .max = 10.0, .doc = "every touchdown signal held this long before DISARMED"});
    v("touchdown_max_vz_m_s", touchdown_max_vz_m_s, {.unit = "m/s", .min = 0.01, .max = 1.0, .doc = "no vertical motion: |v_z| at most this"});
    v("land_settle_s", land_settle_s, {.unit = "s", .min = 0.0, .max = 60.0, .doc = "height reference at 0 this long: idle (and DISARM accepted)"});
    v("link_loss_land_s", link_loss_land_s, {.unit = "s", .min = 0.1, .max = 600.0, .doc = "no reference or command from the holder this long while flying: LANDING (LINK_LOST)"});
    v("max_future_stamp_s", max_future_stamp_s, {.unit = "s", .min = 0.0, .max = 10.0, .doc = "references stamped further ahead of the receiver clock are refused"});
    v("recover_in_air", recover_in_air, {.doc = "FAILSAFE -> HOVER in the air once every input is healthy again"});
    v("recovery_healthy_s", recovery_healthy_s, {.unit = "s", .min = 0.0, .max = 60.0, .doc = "inputs healthy this long before that recovery"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const ModeConfig&) const = default;
};

struct ControllerConfig {
  geometry::CameraConfig camera;
  EstimatorConfig estimator;
  GuidanceConfig guidance;
  ModeConfig modes;

  template <class V>
  void visit(V& v) {
    v.section("camera", camera);
    v.section("estimator", estimator);
    v.section("guidance", guidance);
    v.section("modes", modes);
  }
  void validate() const { config::validate(*this); }  // all sections plus cross-field checks
  bool operator==(const ControllerConfig&) const = default;
};

}  // namespace edgeflight::controller
