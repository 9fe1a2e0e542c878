#include "edgeflow_node/gyro_shift.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace edgeflight::edgeflow_node {
namespace {

constexpr std::uint64_t kMs = 1'000'000;

TEST(GyroShift, IntegratesConstantRateExactly) {
  GyroShift g(64);
  for (int i = 0; i <= 20; ++i) ASSERT_EQ(g.add(static_cast<std::uint64_t>(i) * 2 * kMs, {0.5, -1.0, 2.0}), GyroShift::AddResult::kOk);
  Eigen::Vector3d d;
  ASSERT_TRUE(g.integrate(3 * kMs, 33 * kMs, 10 * kMs, d));  // ends between samples
  EXPECT_NEAR(d.x(), 0.5 * 0.030, 1e-12);
  EXPECT_NEAR(d.y(), -1.0 * 0.030, 1e-12);
  EXPECT_NEAR(d.z(), 2.0 * 0.030, 1e-12);
}

TEST(GyroShift, IntegratesRampWithTrapezoid) {
  GyroShift g(64);
  for (int i = 0; i <= 10; ++i) g.add(static_cast<std::uint64_t>(i) * 10 * kMs, {static_cast<double>(i), 0, 0});
  Eigen::Vector3d d;
  ASSERT_TRUE(g.integrate(0, 100 * kMs, 20 * kMs, d));
  // w(t) = 100 t  ->  integral over 0..0.1 s = 50 * 0.01 = 0.5
  EXPECT_NEAR(d.x(), 0.5, 1e-12);
}

TEST(GyroShift, RejectsBadSamplesAndUncoveredIntervals) {
  GyroShift g(8);
  EXPECT_EQ(g.add(10 * kMs, {NAN, 0, 0}), GyroShift::AddResult::kNonFinite);
  EXPECT_EQ(g.add(10 * kMs, {0, 0, 0}), GyroShift::AddResult::kOk);
  EXPECT_EQ(g.add(10 * kMs, {0, 0, 0}), GyroShift::AddResult::kOutOfOrder);
  EXPECT_EQ(g.add(5 * kMs, {0, 0, 0}), GyroShift::AddResult::kOutOfOrder);
  g.add(20 * kMs, {1, 0, 0});
  Eigen::Vector3d d;
  EXPECT_FALSE(g.integrate(5 * kMs, 15 * kMs, 50 * kMs, d));   // starts before the first sample
  EXPECT_FALSE(g.integrate(15 * kMs, 25 * kMs, 50 * kMs, d));  // ends after the last
  EXPECT_FALSE(g.integrate(11 * kMs, 19 * kMs, 5 * kMs, d));   // gap larger than allowed
  EXPECT_TRUE(g.integrate(11 * kMs, 19 * kMs, 50 * kMs, d));
}

TEST(GyroShift, RingKeepsNewestSamples) {
  GyroShift g(4);
  for (int i = 0; i < 10; ++i) g.add(static_cast<std::uint64_t>(i) * kMs, {1, 0, 0});
  EXPECT_EQ(g.size(), 4u);
  Eigen::Vector3d d;
  EXPECT_FALSE(g.integrate(2 * kMs, 8 * kMs, kMs * 2, d));
  EXPECT_TRUE(g.integrate(6 * kMs, 9 * kMs, kMs * 2, d));
  EXPECT_NEAR(d.x(), 0.003, 1e-12);
}

TEST(RotationShift, PitchUpMovesContentTowardImageBottomWithSimMount) {
  // Simulator mount: image +x = body right, image +y = body backward.
  const Eigen::Matrix3d R_BC = rotation_from_rpy(0, 0, M_PI / 2);
  EXPECT_NEAR((R_BC * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
  EXPECT_NEAR((R_BC * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  const double f = 100;
  // Nose up: the down-looking camera now centres on ground ahead (image top), so what was at
  // the centre moves toward the image bottom (+y).
  auto s = rotation_shift_px({0, 0.01, 0}, R_BC, f, f);
  EXPECT_NEAR(s.y_px, f * std::tan(0.01), 1e-4);
  EXPECT_NEAR(s.x_px, 0, 1e-6);
  // Roll right (right side down): the belly, and so the camera, turns to the left, so ground
  // that was at the centre now lies to the right in the image (+x).
  s = rotation_shift_px({0.01, 0, 0}, R_BC, f, f);
  EXPECT_NEAR(s.x_px, f * std::tan(0.01), 1e-4);
  EXPECT_NEAR(s.y_px, 0, 1e-6);
  // Yaw does not move the image centre.
  s = rotation_shift_px({0, 0, 0.3}, R_BC, f, f);
  EXPECT_NEAR(s.x_px, 0, 1e-6);
  EXPECT_NEAR(s.y_px, 0, 1e-6);
}

}  // namespace
}  // namespace edgeflight::edgeflow_node
