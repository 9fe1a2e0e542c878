#pragma once
// Body rotation over an optical-flow horizon: the gyro integrated from the stamp of the frame an
// axis was compared with to the newest frame's stamp, per image axis, plus the mean rate over the
// newest frame interval (lever-arm correction). Computed once, where the frames are (edgeflow
// service), and published with the flow, so the rotation removed is over the frames really
// compared, not over horizon * dt.
// Fixed ring sized at construction; nothing allocates afterwards.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "edgeflight/geometry/gyro_integrator.hpp"

namespace edgeflight::geometry {

// Stamps of the last frames a flow core holds, newest last, so that "horizon n" (the frame n
// before the newest) names a stamp. Its owner clears it whenever the core forgets its history.
class FrameStamps {
 public:
  explicit FrameStamps(int capacity);  // the core's history length + 1; >= 1 (std::invalid_argument)

  void clear() { count_ = 0; }
  void push(std::uint64_t stamp_ns);  // the oldest falls out when full
  int size() const { return count_; }
  // The stamp `frames_back` frames before the newest (0 = newest); requires frames_back < size().
  std::uint64_t back(int frames_back) const;

 private:
  std::vector<std::uint64_t> ring_;
  int head_ = 0;  // slot of the newest
  int count_ = 0;
};

struct HorizonRotation {
  Eigen::Vector3d dtheta_x_B_rad = Eigen::Vector3d::Zero();  // over the x horizon [rad]
  Eigen::Vector3d dtheta_y_B_rad = Eigen::Vector3d::Zero();  // over the y horizon [rad]
  Eigen::Vector3d w_B_rad_s = Eigen::Vector3d::Zero();       // mean rate over the newest interval
  double horizon_x_s = 0.0;  // newest stamp - stamp of the frame x compared with (0: not held)
  double horizon_y_s = 0.0;
  bool valid = false;  // both horizons held, >= 1, and the gyro covers all three intervals;
                       // the rotations and rate are zero otherwise
};

// Rotation from the frame `horizon_x` (`horizon_y`) before the newest one in `stamps` to the
// newest, and the mean rate from the previous frame to the newest.
HorizonRotation rotation_over_horizons(const GyroIntegrator& gyro, const FrameStamps& stamps, int horizon_x,
                                       int horizon_y);

}  // namespace edgeflight::geometry
