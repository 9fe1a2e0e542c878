#pragma once
// Metric velocity from one EdgeFlow result:
//   1. de-rotation: flow_trans = flow_raw - flow_rot, flow_rot from the body rotation over each
//      axis's horizon that came with the flow result (divided by the horizon: EdgeFlow's flows
//      are per frame);
//   2. V_C = geometry::velocity_from_flow(flow_trans, Z, FOV, w, dt) per image axis (camera
//      velocity along +x_C / +y_C; content moves the other way), Z = stereo depth, else the last
//      valid stereo depth for height_hold_s, else the set-point height (flagged);
//      v_z_C = Z * mean(div) / dt (expansion = moving toward the ground);
//   3. lever arm removed, then one scalar Kalman filter per camera axis, predicting with the
//      tilt model a_B = (-g tan(pitch_sp), g tan(roll_sp), 0) and updating with measurement noise
//      meas_std / quality; innovation gate with re-initialisation after repeated rejections;
//   4. expressed in B through R_BC.
// Axes whose quality is low, flow is implausible or rotation is unknown are not measured (the
// filter only predicts). No allocation, no exceptions after construction.

#include <Eigen/Core>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/controller/config.hpp"
#include "edgeflight/controller/types.hpp"

namespace edgeflight::controller {

class VelocityEstimator {
 public:
  VelocityEstimator(const EstimatorConfig& config, const geometry::CameraModel& camera);  // validates
  void reset();

  // `flow` must already be checked finite with increasing stamps (Controller does it).
  // a_model_B: acceleration the model predicts (tilt set-point), ignored unless use_tilt_model.
  const VelocityEstimate& update(const FlowInput& flow, double setpoint_height_m,
                                 const Eigen::Vector3d& a_model_B_m_s2, Counters& counters);
  const VelocityEstimate& estimate() const { return estimate_; }

  // Height that update() would use for a frame at `stamp_ns` without valid stereo.
  bool has_recent_stereo(std::uint64_t stamp_ns) const;

 private:
  struct Axis {
    double v_m_s = 0.0;
    double var_m2_s2 = 0.0;
    bool initialised = false;
    int rejections = 0;
    std::uint64_t last_measured_ns = 0;
  };
  void measure(Axis& axis, double z_m_s, float quality, std::uint64_t stamp_ns, Counters& counters);

  EstimatorConfig config_;
  geometry::CameraModel camera_;
  Axis axes_C_[3];
  std::uint64_t last_stamp_ns_ = 0;
  bool have_stamp_ = false;
  double last_stereo_height_m_ = 0.0;
  std::uint64_t last_stereo_ns_ = 0;
  bool have_stereo_ = false;
  VelocityEstimate estimate_;
};

}  // namespace edgeflight::controller
