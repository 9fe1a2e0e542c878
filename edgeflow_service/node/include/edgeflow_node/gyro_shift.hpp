#pragma once
// Rotation between two frame stamps from body-rate samples, and the image shift it causes.
// Pure (no DDS, no clocks); the ring is sized once, so adding samples never allocates.
//
// Frames: B body (forward-right-down), C camera (x = image right, y = image down, z = optical
// axis). R_BC rotates C-vectors into B. For a camera turning by a small angle dtheta_C, a ground
// point near the optical axis moves in the image by
//   du = -f_x * dtheta_C.y,   dv = +f_y * dtheta_C.x
// (content moves opposite to the camera's turn: pitching the camera's y axis sweeps content
// toward -x). Rotation about the optical axis moves nothing at the image centre and is ignored.
#include <Eigen/Dense>

#include <cstdint>
#include <vector>

#include "edgeflow/edgeflow.hpp"

namespace edgeflight::edgeflow_node {

class GyroShift {
 public:
  explicit GyroShift(std::size_t capacity = 2048);

  enum class AddResult : std::uint8_t { kOk, kNonFinite, kOutOfOrder };
  // Samples must have strictly increasing stamps; others are rejected (the caller counts them).
  AddResult add(std::uint64_t stamp_ns, const Eigen::Vector3d& w_B_rad_s);

  // Integrated rotation of B from t0 to t1 [rad], trapezoid rule with linear interpolation at
  // both ends. False when samples do not cover [t0, t1] or a gap exceeds max_gap_ns.
  bool integrate(std::uint64_t t0_ns, std::uint64_t t1_ns, std::uint64_t max_gap_ns,
                 Eigen::Vector3d& dtheta_B_rad) const;

  std::size_t size() const { return count_; }
  void clear() { count_ = 0; }

 private:
  struct Sample {
    std::uint64_t t_ns;
    Eigen::Vector3d w;
  };
  const Sample& at(std::size_t i) const { return ring_[(head_ + ring_.size() - count_ + i) % ring_.size()]; }
  Eigen::Vector3d rate_at(std::uint64_t t_ns, std::size_t after) const;

  std::vector<Sample> ring_;
  std::size_t head_ = 0;   // next write position
  std::size_t count_ = 0;
};

// Image shift caused by the rotation dtheta_B (content convention, see above).
edgeflow::Shift rotation_shift_px(const Eigen::Vector3d& dtheta_B_rad, const Eigen::Matrix3d& R_BC, double f_x_px,
                                  double f_y_px);

// R_BC from roll, pitch, yaw (ZYX) of C in B [rad] — the simulator's mounting convention.
Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad);

}  // namespace edgeflight::edgeflow_node
