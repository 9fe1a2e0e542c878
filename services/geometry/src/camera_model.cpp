#include "edgeflight/geometry/camera_model.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace edgeflight::geometry {

Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

CameraModel::CameraModel(const CameraConfig& config) : config_(config) {
  config_.validate();
  R_BC_ = rotation_from_rpy(config_.mount_roll_rad, config_.mount_pitch_rad, config_.mount_yaw_rad);
  p_BC_m_ = Eigen::Vector3d(config_.lever_x_m, config_.lever_y_m, config_.lever_z_m);
}

Eigen::Vector2d CameraModel::rotational_flow_px(const Eigen::Vector3d& dtheta_B_rad) const {
  const Eigen::Vector3d dtheta_C = R_BC_.transpose() * dtheta_B_rad;
  return {-px_per_rad_x() * dtheta_C.y(), px_per_rad_y() * dtheta_C.x()};
}

Eigen::Vector3d CameraModel::camera_to_body_velocity(const Eigen::Vector3d& v_C_m_s,
                                                     const Eigen::Vector3d& w_B_rad_s) const {
  // v_camera_B = v_B + w_B x p_BC
  return R_BC_ * v_C_m_s - w_B_rad_s.cross(p_BC_m_);
}

double velocity_from_flow(double flow_px, double height_m, double fov_rad, int width_px, double dt_s) {
  if (!std::isfinite(flow_px) || !std::isfinite(height_m) || !std::isfinite(fov_rad) || !std::isfinite(dt_s) ||
      width_px <= 0 || !(dt_s > 0.0)) {
    return 0.0;
  }
  return -height_m * std::tan(flow_px * fov_rad / width_px) / dt_s;
}

}  // namespace edgeflight::geometry
