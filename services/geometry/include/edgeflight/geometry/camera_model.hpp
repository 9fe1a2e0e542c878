#pragma once
// Camera geometry for de-rotation and camera -> body conversion.
//
// Rotational flow. A static point seen at the image centre, camera rotating by the small
// rotation vector dtheta_C (camera frame; x_C image right, y_C image down, z_C optical axis):
//   rotation +about y_C swings the optical axis toward +x_C -> content moves toward -x;
//   rotation +about x_C swings the optical axis toward -y_C -> content moves toward +y.
//   flow_rot_x_px = -k_x * dtheta_C.y,   flow_rot_y_px = +k_y * dtheta_C.x,   dtheta_C = R_BC^T dtheta_B
// with k = w / FOV [px/rad], the inverse of the px -> angle mapping (p * FOV / w) of
// velocity_from_flow. (For EdgeFlow's whole-image line fit this is also what a pinhole
// camera gives: the intercept of the rotation field fx (1 + (u/fx)^2) dtheta over the image is
// fx (1 + tan^2(FOV/2)/3) dtheta, within 1 % of (w/FOV) dtheta at 57.4 deg.) Rotation about the
// optical axis causes no flow at the centre and is ignored.
// With the default mounting (R_BC = yaw +90 deg): flow_rot_x = +k_x * roll, flow_rot_y = +k_y * pitch.

#include <Eigen/Core>

#include "edgeflight/config/param.hpp"

namespace edgeflight::geometry {

inline constexpr double kPi = 3.14159265358979323846;

// Downward stereo camera. Frames: body B forward-right-down; camera C x = image right (columns),
// y = image down (rows), z = optical axis. R_BC comes from the mounting roll/pitch/yaw (ZYX, C in
// B), the same parametrisation and default as the simulator (hw_bridge/sim CameraConfig):
// yaw +90 deg gives x_C = y_B (right), y_C = -x_B (backward), z_C = z_B (down), i.e. the camera
// looks down with the top of the image pointing forward.
struct CameraConfig {
  int width_px = 128;
  int height_px = 96;
  double fov_x_rad = 57.4 * kPi / 180.0;
  double fov_y_rad = 44.5 * kPi / 180.0;
  double mount_roll_rad = 0.0;
  double mount_pitch_rad = 0.0;
  double mount_yaw_rad = kPi / 2.0;
  // Stereo-rig centre in B [m]: body rotation moves the camera by w_B x p_BC, removed from V.
  double lever_x_m = 0.0;
  double lever_y_m = 0.0;
  double lever_z_m = 0.0;

  template <class V>
  void visit(V& v) {
    v("width_px", width_px, {.unit = "px", .min = 8, .max = 4096, .doc = "image width (the frames' width where they carry it)"});
    v("height_px", height_px, {.unit = "px", .min = 8, .max = 4096, .doc = "image height"});
    v("fov_x_rad", fov_x_rad, {.unit = "rad", .min = 0.01, .max = 3.0, .doc = "field of view along image x"});
    v("fov_y_rad", fov_y_rad, {.unit = "rad", .min = 0.01, .max = 3.0, .doc = "field of view along image y"});
    v("mount_roll_rad", mount_roll_rad, {.unit = "rad", .min = -kPi, .max = kPi, .doc = "mounting roll of C in B (ZYX)"});
    v("mount_pitch_rad", mount_pitch_rad, {.unit = "rad", .min = -kPi, .max = kPi, .doc = "mounting pitch of C in B"});
    v("mount_yaw_rad", mount_yaw_rad, {.unit = "rad", .min = -kPi, .max = kPi, .doc = "mounting yaw of C in B (+90 deg: image top = forward)"});
    v("lever_x_m", lever_x_m, {.unit = "m", .min = -1.0, .max = 1.0, .doc = "stereo-rig centre in B, x (forward)"});
    v("lever_y_m", lever_y_m, {.unit = "m", .min = -1.0, .max = 1.0, .doc = "stereo-rig centre in B, y (right)"});
    v("lever_z_m", lever_z_m, {.unit = "m", .min = -1.0, .max = 1.0, .doc = "stereo-rig centre in B, z (down)"});
  }
  void validate() const { config::validate(*this); }  // keys relative to the struct
  bool operator==(const CameraConfig&) const = default;
};


// Rotation of a frame from ZYX Euler angles (roll about x, pitch about y, yaw about z), the
// simulator's convention.
Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);

class CameraModel {
 public:
  explicit CameraModel(const CameraConfig& config);  // validates

  const CameraConfig& config() const { return config_; }
  const Eigen::Matrix3d& R_BC() const { return R_BC_; }
  const Eigen::Vector3d& p_BC_m() const { return p_BC_m_; }
  double px_per_rad_x() const { return config_.width_px / config_.fov_x_rad; }
  double px_per_rad_y() const { return config_.height_px / config_.fov_y_rad; }

  // Content motion [px] (x, y) caused by the body rotating by dtheta_B [rad].
  Eigen::Vector2d rotational_flow_px(const Eigen::Vector3d& dtheta_B_rad) const;
  // Velocity of the camera expressed in C -> velocity of the body origin in B, given the body rates.
  Eigen::Vector3d camera_to_body_velocity(const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_B_rad_s) const;

 private:
  CameraConfig config_;
  Eigen::Matrix3d R_BC_;
  Eigen::Vector3d p_BC_m_;
};

// Camera velocity [m/s] along the image axis from a per-frame flow.
//   V_camera = -h * tan(p * FOV / w) / dt
// The minus sign: content moving toward +x means the camera moved toward -x (DESIGN.md:
// "Velocity vx = camera velocity along image +x"). The paper's V = h*tan(p*FOV/w)/dt is the
// magnitude relation. Returns 0 for dt <= 0, width <= 0 or non-finite input.
double velocity_from_flow(double flow_px, double height_m, double fov_rad, int width_px,
                          double dt_s);

}  // namespace edgeflight::geometry
