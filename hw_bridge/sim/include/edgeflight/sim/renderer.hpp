#pragma once
// Ray-casting stereo renderer: each pixel's ray is intersected with the ground plane z_W = 0
// for the full 6-DOF camera pose, and the texture is sampled trilinearly with the mip level
// chosen from the ray's footprint on the ground. Optional motion blur averages several
// sub-exposure renders; vignetting and Gaussian read noise are applied before quantisation.
//
// Pinhole model (pixel-index coordinates, pixel (u, v) = column u, row v, centre at integers):
//   u = cx + fx * x_C / z_C,  v = cy + fy * y_C / z_C,
//   fx = (width / 2) / tan(fov_x / 2), fy = (height / 2) / tan(fov_y / 2),
//   cx = (width - 1) / 2, cy = (height - 1) / 2.
// Stereo: left camera at -baseline/2 along x_C, right at +baseline/2, so a ground point at
// depth z has disparity u_left - u_right = fx * baseline / z.
//
// Inputs: body poses during the exposure, the texture (shared, read-only).
// Outputs: 8-bit images written into caller buffers of width*height bytes each.
// No allocation after construction.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "edgeflight/sim/camera_effects.hpp"
#include "edgeflight/sim/config.hpp"
#include "edgeflight/sim/rng.hpp"
#include "edgeflight/sim/texture.hpp"
#include "edgeflight/sim/types.hpp"

namespace edgeflight::sim {

// The k-th of a frame's motion-blur sub-exposure instants relative to its mid-exposure stamp:
// evenly inside [-E/2, +E/2]; one sample is the stamp itself. Both simulators render with it.
inline double sub_exposure_offset_s(const CameraConfig& camera, int k) {
  const int n = camera.motion_blur_samples;
  return n == 1 ? 0.0 : camera.exposure_s * ((k + 0.5) / n - 0.5);
}

class StereoRenderer {
 public:
  // Validates `config` (throws std::invalid_argument) and precomputes the per-pixel rays and
  // vignetting gains. `noise_seed` drives the read noise.
  StereoRenderer(const CameraConfig& config, std::shared_ptr<const Texture> texture,
                 std::uint64_t noise_seed);

  int width_px() const { return width_; }
  int height_px() const { return height_; }
  double fx_px() const { return fx_; }
  double fy_px() const { return fy_; }
  double cx_px() const { return cx_; }
  double cy_px() const { return cy_; }
  const Eigen::Matrix3d& R_BC() const { return R_BC_; }

  CameraPose left_camera_pose(const BodyPose& pose) const { return camera_pose(pose, -0.5); }
  CameraPose right_camera_pose(const BodyPose& pose) const { return camera_pose(pose, +0.5); }

  // Renders both cameras, averaging one render per entry of `sub_exposure_poses` (motion blur;
  // pass one pose for none). `left` and `right` hold width*height bytes. Returns false (and
  // writes nothing) when a buffer is null or no pose is given. `stamp_ns` (mid-exposure) drives
  // the flicker; the right camera's principal point is moved by -right_disparity_offset_px.
  // `blur` (optional): the body's poses at the start and end of the frame's blur time
  // (FrameFate::blur_time_s); both cameras are box-blurred along each image axis by the left
  // image centre's motion between them. Then the frame gain and lens distortion, before
  // vignetting and noise.
  struct BlurSpan {
    BodyPose from, to;
  };
  bool render(std::span<const BodyPose> sub_exposure_poses, std::uint8_t* left, std::uint8_t* right,
              std::uint64_t stamp_ns = 0, const BlurSpan* blur = nullptr);

  // The left image centre's ground point seen from `from`, projected from `to` [px]; false (and
  // 0, 0) when the centre ray misses the ground or the point is behind the camera.
  bool centre_motion_px(const BodyPose& from, const BodyPose& to, double& du_px, double& dv_px) const;

  // Noise-free, unquantised radiance of one camera (no vignetting), added as
  // `weight * value` into `accum` (width*height floats), with the principal point at
  // (cx + cx_shift_px, cy). Used by render() and by tests.
  void accumulate_radiance(const CameraPose& T_WC, float weight, float* accum, double cx_shift_px = 0.0) const;

  // Where a world point appears in a camera (pixel-index coordinates); false if behind it.
  bool project(const CameraPose& T_WC, const Eigen::Vector3d& p_W_m, double& u_px, double& v_px) const;

 private:
  CameraPose camera_pose(const BodyPose& pose, double side) const;
  void finish(const float* accum, std::uint8_t* out, float frame_gain);

  CameraConfig config_;
  std::shared_ptr<const Texture> texture_;
  int width_ = 0;
  int height_ = 0;
  double fx_ = 0.0, fy_ = 0.0, cx_ = 0.0, cy_ = 0.0;
  Eigen::Matrix3d R_BC_ = Eigen::Matrix3d::Identity();
  std::vector<float> vignette_gain_;  // per pixel, includes config.gain
  std::vector<float> accum_left_;
  std::vector<float> accum_right_;
  std::vector<float> noise_table_;    // standard normal samples (Box-Muller), indexed randomly
  Pcg32 noise_rng_;
  FrameGain frame_gain_;
  FrameBlur frame_blur_;
  LensDistortion distortion_;
  std::vector<float> distorted_;      // remap target when distortion is on
};

// Rotation of B in W from ZYX Euler angles (roll, pitch, yaw).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy_rad);

}  // namespace edgeflight::sim
