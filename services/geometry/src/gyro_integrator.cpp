#include "edgeflight/geometry/gyro_integrator.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::geometry {

GyroIntegrator::GyroIntegrator(const GyroConfig& config) : config_(config) {
  config_.validate();
  ring_.resize(static_cast<std::size_t>(config_.buffer_size));
}

void GyroIntegrator::reset() {
  head_ = 0;
  count_ = 0;
}

const GyroIntegrator::Sample& GyroIntegrator::at(int i) const {
  const int cap = static_cast<int>(ring_.size());
  return ring_[static_cast<std::size_t>((head_ - count_ + i + 2 * cap) % cap)];
}

std::uint64_t GyroIntegrator::newest_stamp_ns() const { return count_ == 0 ? 0 : at(count_ - 1).stamp_ns; }

GyroIntegrator::PushStatus GyroIntegrator::push(std::uint64_t stamp_ns, const Eigen::Vector3d& w_B_rad_s) {
  if (!w_B_rad_s.allFinite()) return PushStatus::kNonFinite;
  if (count_ > 0 && stamp_ns <= newest_stamp_ns()) return PushStatus::kOutOfOrder;
  const int cap = static_cast<int>(ring_.size());
  ring_[static_cast<std::size_t>(head_)] = Sample{stamp_ns, w_B_rad_s};
  head_ = (head_ + 1) % cap;
  count_ = std::min(count_ + 1, cap);
  return PushStatus::kAccepted;
}

GyroIntegrator::Result GyroIntegrator::integrate(std::uint64_t t0_ns, std::uint64_t t1_ns) const {
  Result r;
  if (t1_ns <= t0_ns) {
    r.status = Status::kBadInterval;
    return r;
  }
  if (count_ == 0) {
    r.status = Status::kNoData;
    return r;
  }
  // Seconds relative to t0 (negative before it; C++20 makes the unsigned -> signed wrap exact)
  // keep the arithmetic precise for 1e18 ns stamps.
  auto rel = [t0_ns](std::uint64_t t) {
    return static_cast<double>(static_cast<std::int64_t>(t - t0_ns)) * 1e-9;
  };
  const double t1 = rel(t1_ns);
  const Sample& first = at(0);
  const Sample& last = at(count_ - 1);
  const double tf = rel(first.stamp_ns);
  const double tl = rel(last.stamp_ns);
  if (tf > config_.max_extrapolation_s || tl < t1 - config_.max_extrapolation_s) {
    r.status = Status::kNotCovered;
    return r;
  }
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  if (tf > 0.0) acc += first.w_B_rad_s * std::min(tf, t1);  // hold the first rate back to t0
  for (int i = 0; i + 1 < count_; ++i) {
    const Sample& a = at(i);
    const Sample& b = at(i + 1);
    if (b.stamp_ns <= t0_ns) continue;
    if (a.stamp_ns >= t1_ns) break;
    const double ta = rel(a.stamp_ns);
    const double tb = rel(b.stamp_ns);
    if (tb - ta > config_.max_gap_s) {
      r.status = Status::kGap;
      return r;
    }
    const double lo = std::max(ta, 0.0);
    const double hi = std::min(tb, t1);
    if (hi <= lo) continue;
    const double span = tb - ta;
    const Eigen::Vector3d w_lo = a.w_B_rad_s + (b.w_B_rad_s - a.w_B_rad_s) * ((lo - ta) / span);
    const Eigen::Vector3d w_hi = a.w_B_rad_s + (b.w_B_rad_s - a.w_B_rad_s) * ((hi - ta) / span);
    acc += 0.5 * (w_lo + w_hi) * (hi - lo);
  }
  if (tl < t1) acc += last.w_B_rad_s * (t1 - std::max(tl, 0.0));  // hold the newest rate up to t1
  r.dtheta_B_rad = acc;
  r.status = Status::kOk;
  return r;
}

const char* to_string(GyroIntegrator::PushStatus s) {
  switch (s) {
    case GyroIntegrator::PushStatus::kAccepted: return "accepted";
    case GyroIntegrator::PushStatus::kNonFinite: return "non_finite";
    case GyroIntegrator::PushStatus::kOutOfOrder: return "out_of_order";
  }
  return "?";
}

const char* to_string(GyroIntegrator::Status s) {
  switch (s) {
    case GyroIntegrator::Status::kOk: return "ok";
    case GyroIntegrator::Status::kBadInterval: return "bad_interval";
    case GyroIntegrator::Status::kNoData: return "no_data";
    case GyroIntegrator::Status::kNotCovered: return "not_covered";
    case GyroIntegrator::Status::kGap: return "gap";
  }
  return "?";
}

}  // namespace edgeflight::geometry
