#include "edgeflight/geometry/horizon_rotation.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace edgeflight::geometry {

FrameStamps::FrameStamps(int capacity) {
  if (capacity < 1) throw std::invalid_argument("FrameStamps: capacity " + std::to_string(capacity) + " < 1");
  ring_.assign(static_cast<std::size_t>(capacity), 0);
}

void FrameStamps::push(std::uint64_t stamp_ns) {
  const int cap = static_cast<int>(ring_.size());
  head_ = (head_ + 1) % cap;
  ring_[static_cast<std::size_t>(head_)] = stamp_ns;
  count_ = std::min(count_ + 1, cap);
}

std::uint64_t FrameStamps::back(int frames_back) const {
  const int cap = static_cast<int>(ring_.size());
  return ring_[static_cast<std::size_t>(((head_ - frames_back) % cap + cap) % cap)];
}

HorizonRotation rotation_over_horizons(const GyroIntegrator& gyro, const FrameStamps& stamps, int horizon_x,
                                       int horizon_y) {
  HorizonRotation out;
  const int held = stamps.size() - 1;  // earlier frames
  if (horizon_x < 1 || horizon_y < 1 || horizon_x > held || horizon_y > held) return out;
  const std::uint64_t t_ns = stamps.back(0);
  auto span_s = [&](int n) { return static_cast<double>(t_ns - stamps.back(n)) * 1e-9; };
  out.horizon_x_s = span_s(horizon_x);
  out.horizon_y_s = span_s(horizon_y);
  const auto rx = gyro.integrate(stamps.back(horizon_x), t_ns);
  const auto ry = horizon_y == horizon_x ? rx : gyro.integrate(stamps.back(horizon_y), t_ns);
  const auto r1 = horizon_x == 1 ? rx : horizon_y == 1 ? ry : gyro.integrate(stamps.back(1), t_ns);
  if (!rx.valid() || !ry.valid() || !r1.valid()) return out;
  out.dtheta_x_B_rad = rx.dtheta_B_rad;
  out.dtheta_y_B_rad = ry.dtheta_B_rad;
  out.w_B_rad_s = r1.dtheta_B_rad / span_s(1);
  out.valid = true;
  return out;
}

}  // namespace edgeflight::geometry
