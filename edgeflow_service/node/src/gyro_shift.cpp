#include "edgeflow_node/gyro_shift.hpp"

#include <cmath>

namespace edgeflight::edgeflow_node {

GyroShift::GyroShift(std::size_t capacity) : ring_(capacity < 2 ? 2 : capacity) {}

GyroShift::AddResult GyroShift::add(std::uint64_t stamp_ns, const Eigen::Vector3d& w_B_rad_s) {
  if (!w_B_rad_s.allFinite()) return AddResult::kNonFinite;
  if (count_ > 0 && stamp_ns <= at(count_ - 1).t_ns) return AddResult::kOutOfOrder;
  ring_[head_] = {stamp_ns, w_B_rad_s};
  head_ = (head_ + 1) % ring_.size();
  if (count_ < ring_.size()) ++count_;
  return AddResult::kOk;
}

Eigen::Vector3d GyroShift::rate_at(std::uint64_t t_ns, std::size_t after) const {
  const Sample& b = at(after);
  const Sample& a = at(after - 1);
  const double u = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return a.w + u * (b.w - a.w);
}

bool GyroShift::integrate(std::uint64_t t0_ns, std::uint64_t t1_ns, std::uint64_t max_gap_ns,
                          Eigen::Vector3d& dtheta_B_rad) const {
  dtheta_B_rad.setZero();
  if (t1_ns <= t0_ns || count_ < 2) return false;
  if (at(0).t_ns > t0_ns || at(count_ - 1).t_ns < t1_ns) return false;
  // First sample strictly after t0.
  std::size_t i = 1;
  while (i < count_ && at(i).t_ns <= t0_ns) ++i;
  std::uint64_t t_prev = t0_ns;
  Eigen::Vector3d w_prev = rate_at(t0_ns, i);
  for (; i < count_; ++i) {
    const Sample& s = at(i);
    if (s.t_ns - at(i - 1).t_ns > max_gap_ns) return false;
    const bool last = s.t_ns >= t1_ns;
    const std::uint64_t t = last ? t1_ns : s.t_ns;
    const Eigen::Vector3d w = last ? rate_at(t1_ns, i) : s.w;
    dtheta_B_rad += 0.5 * (w + w_prev) * static_cast<double>(t - t_prev) * 1e-9;
    if (last) return true;
    t_prev = t;
    w_prev = w;
  }
  return false;
}

edgeflow::Shift rotation_shift_px(const Eigen::Vector3d& dtheta_B_rad, const Eigen::Matrix3d& R_BC, double f_x_px,
                                  double f_y_px) {
  const Eigen::Vector3d dtheta_C = R_BC.transpose() * dtheta_B_rad;
  edgeflow::Shift s;
  s.x_px = static_cast<float>(-f_x_px * std::tan(dtheta_C.y()));
  s.y_px = static_cast<float>(f_y_px * std::tan(dtheta_C.x()));
  return s;
}

Eigen::Matrix3d rotation_from_rpy(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace edgeflight::edgeflow_node
