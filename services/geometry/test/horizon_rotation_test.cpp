// Rotation over each axis's horizon: integrated between the exact stamps of the compared frames
// (irregular frame intervals, where horizon * mean dt would be wrong), the last-interval rate,
// the ring's history limits and invalid results.
#include <gtest/gtest.h>

#include "edgeflight/geometry/horizon_rotation.hpp"

namespace geo = edgeflight::geometry;
using Eigen::Vector3d;

namespace {

constexpr std::uint64_t kT0 = 1'700'000'000'000'000'000ull;
constexpr std::uint64_t kImuPeriod = 2'000'000;

// Rate w(t) = (t, 0.5, -2 t) [rad/s], t in s since kT0: its integral is (t^2/2, 0.5 t, -t^2),
// exact for the piecewise-linear trapezoid at sample instants.
geo::GyroIntegrator ramp(double duration_s) {
  geo::GyroIntegrator g(geo::GyroConfig{});
  for (std::uint64_t t = kT0; t <= kT0 + static_cast<std::uint64_t>(duration_s * 1e9); t += kImuPeriod) {
    const double s = static_cast<double>(t - kT0) * 1e-9;
    g.push(t, Vector3d(s, 0.5, -2.0 * s));
  }
  return g;
}
Vector3d turn(double a_s, double b_s) {
  return Vector3d(0.5 * (b_s * b_s - a_s * a_s), 0.5 * (b_s - a_s), -(b_s * b_s - a_s * a_s));
}
std::uint64_t at(double s) { return kT0 + static_cast<std::uint64_t>(std::llround(s * 1e9)); }

TEST(FrameStamps, KeepsTheNewestUpToItsCapacity) {
  geo::FrameStamps s(3);
  EXPECT_EQ(s.size(), 0);
  for (int k = 1; k <= 5; ++k) s.push(static_cast<std::uint64_t>(k));
  ASSERT_EQ(s.size(), 3);
  EXPECT_EQ(s.back(0), 5u);
  EXPECT_EQ(s.back(2), 3u);
  s.clear();
  EXPECT_EQ(s.size(), 0);
  s.push(9);
  EXPECT_EQ(s.back(0), 9u);
  EXPECT_THROW(geo::FrameStamps(0), std::invalid_argument);
}

TEST(HorizonRotation, IntegratesBetweenTheComparedFramesExactStamps) {
  const auto g = ramp(1.0);
  geo::FrameStamps s(11);
  // Irregular frame intervals (a dropped frame between 0.10 and 0.18): horizon 3 back from 0.22
  // starts at 0.10 s, not at 0.22 - 3 * mean interval.
  for (double t : {0.06, 0.10, 0.18, 0.20, 0.22}) s.push(at(t));
  const auto r = geo::rotation_over_horizons(g, s, 3, 1);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.horizon_x_s, 0.12, 1e-12);
  EXPECT_NEAR(r.horizon_y_s, 0.02, 1e-12);
  EXPECT_LT((r.dtheta_x_B_rad - turn(0.10, 0.22)).norm(), 1e-12);
  EXPECT_LT((r.dtheta_y_B_rad - turn(0.20, 0.22)).norm(), 1e-12);
  EXPECT_LT((r.w_B_rad_s - turn(0.20, 0.22) / 0.02).norm(), 1e-9);
}

TEST(HorizonRotation, InvalidOutsideTheHistoryOrTheGyro) {
  const auto g = ramp(0.5);
  geo::FrameStamps s(4);
  s.push(at(0.1));
  EXPECT_FALSE(geo::rotation_over_horizons(g, s, 1, 1).valid) << "one frame: nothing compared";
  s.push(at(0.14));
  EXPECT_TRUE(geo::rotation_over_horizons(g, s, 1, 1).valid);
  EXPECT_FALSE(geo::rotation_over_horizons(g, s, 2, 1).valid) << "horizon beyond the frames held";
  EXPECT_FALSE(geo::rotation_over_horizons(g, s, 0, 1).valid);
  s.push(at(0.9));  // the gyro ends at 0.5 s
  const auto r = geo::rotation_over_horizons(g, s, 1, 1);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.dtheta_x_B_rad, Vector3d::Zero());
  EXPECT_EQ(r.w_B_rad_s, Vector3d::Zero());
}

}  // namespace
