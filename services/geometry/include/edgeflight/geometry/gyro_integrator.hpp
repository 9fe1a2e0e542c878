#pragma once
// Integrates body rates w_B between two frame stamps (trapezoid on the piecewise-linear rate
// through the buffered samples; samples straddling the interval ends are interpolated, the ends
// may lie up to max_extrapolation_s outside the buffer where the nearest rate is held).
// Inputs: IMU samples in increasing stamp order. Output: rotation vector dtheta_B [rad]
// (small-angle: the integral of w_B, good to second order for the few degrees between frames).
// Fixed ring sized at construction; nothing allocates afterwards.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "edgeflight/config/param.hpp"


namespace edgeflight::geometry {

// Fixed ring of IMU samples, integrated between frame stamps.
struct GyroConfig {
  int buffer_size = 512;            // samples kept (>= 1 s at 500 Hz, horizon 10 at 25 Hz needs 0.4 s)
  double max_gap_s = 0.02;          // larger spacing between samples inside an interval -> invalid
  // A flow result that arrives before the IMU samples up to its frame stamp waits for them this
  // long (reception time); after that it is processed with the newest rate held, if the interval
  // end is at most max_extrapolation_s beyond the newest sample, else without de-rotation.
  double max_wait_s = 0.03;
  double max_extrapolation_s = 0.02;

  template <class V>
  void visit(V& v) {
    v("buffer_size", buffer_size, {.unit = "samples", .min = 2, .max = 100000, .doc = "IMU samples kept in the ring"});
    v("max_gap_s", max_gap_s, {.unit = "s", .min = 1e-4, .max = 1.0, .doc = "larger spacing between samples inside an interval: invalid"});
    v("max_wait_s", max_wait_s, {.unit = "s", .min = 0.0, .max = 0.2, .doc = "an input waits this long for the IMU to cover its stamp"});
    v("max_extrapolation_s", max_extrapolation_s, {.unit = "s", .min = 0.0, .max = 0.1, .doc = "interval end at most this beyond the newest sample (rate held)"});
  }
  void validate() const { config::validate(*this); }  // keys relative to the struct
  bool operator==(const GyroConfig&) const = default;
};


class GyroIntegrator {
 public:
  enum class Status : std::uint8_t {
    kOk,
    kBadInterval,  // t1 <= t0
    kNoData,       // buffer empty
    kNotCovered,   // interval starts before / ends after the buffered samples (beyond extrapolation)
    kGap,          // two samples inside the interval further apart than max_gap_s
  };
  struct Result {
    Eigen::Vector3d dtheta_B_rad = Eigen::Vector3d::Zero();
    Status status = Status::kNoData;
    bool valid() const { return status == Status::kOk; }
  };

  explicit GyroIntegrator(const GyroConfig& config);  // validates, allocates the ring

  enum class PushStatus : std::uint8_t { kAccepted, kNonFinite, kOutOfOrder };
  // kNonFinite for NaN/Inf rates, kOutOfOrder for a stamp not newer than the newest sample.
  PushStatus push(std::uint64_t stamp_ns, const Eigen::Vector3d& w_B_rad_s);
  Result integrate(std::uint64_t t0_ns, std::uint64_t t1_ns) const;
  void reset();

  int size() const { return count_; }
  std::uint64_t newest_stamp_ns() const;

 private:
  struct Sample {
    std::uint64_t stamp_ns = 0;
    Eigen::Vector3d w_B_rad_s = Eigen::Vector3d::Zero();
  };
  const Sample& at(int i) const;  // 0 = oldest

  GyroConfig config_;
  std::vector<Sample> ring_;
  int head_ = 0;   // next write slot
  int count_ = 0;
};

const char* to_string(GyroIntegrator::Status s);
const char* to_string(GyroIntegrator::PushStatus s);

// How long an input (a frame, a flow result) has waited for the gyro to cover its stamp. A gap
// between two looks longer than max_step_ns counts as max_step_ns: the process, or the whole
// machine, was stalled, and the IMU's publisher most likely with it. Counting the stall in full
// would give up on samples still on their way, so the same inputs would be de-rotated or not
// depending on when the machine hiccupped, and a replayed recording would not reproduce.
class CoverageWait {
 public:
  CoverageWait() = default;
  CoverageWait(std::uint64_t max_wait_ns, std::uint64_t max_step_ns) : max_wait_ns_(max_wait_ns), max_step_ns_(max_step_ns) {}

  void start(std::uint64_t now_ns) {
    active_ = true;
    waited_ns_ = 0;
    last_look_ns_ = now_ns;
  }
  void stop() { active_ = false; }
  // Counts the time since the previous look (at most max_step_ns); true once max_wait_ns is reached.
  bool expired(std::uint64_t now_ns) {
    if (!active_) return false;
    if (now_ns > last_look_ns_) waited_ns_ += now_ns - last_look_ns_ < max_step_ns_ ? now_ns - last_look_ns_ : max_step_ns_;
    last_look_ns_ = now_ns > last_look_ns_ ? now_ns : last_look_ns_;
    return waited_ns_ >= max_wait_ns_;
  }

 private:
  std::uint64_t max_wait_ns_ = 0;
  std::uint64_t max_step_ns_ = 0;
  std::uint64_t waited_ns_ = 0;
  std::uint64_t last_look_ns_ = 0;
  bool active_ = false;
};


}  // namespace edgeflight::geometry
