#include "edgeflight/edgeflow/height_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace edgeflight::edgeflow {
namespace {

constexpr double kBf = 0.06 * 111.0;  // baseline * focal length of the 128 px board [px m]
constexpr double kDt = 0.04;          // 25 Hz

double disparity_at(double h) { return kBf / h; }

TEST(HeightFilter, NothingBeforeTheFirstMeasurement) {
  HeightFilter f;
  const HeightEstimate e = f.update(0.0, false, 0.0, kBf);
  EXPECT_FALSE(f.initialised());
  EXPECT_FALSE(e.valid);
  EXPECT_FALSE(e.measured);
  // A non-positive "measurement" does not start it either.
  EXPECT_FALSE(f.update(0.04, true, -1.0, kBf).valid);
  EXPECT_FALSE(f.initialised());
}

TEST(HeightFilter, AveragesNoiseOfAConstantHeight) {
  HeightFilter f;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.4);
  double sq_raw = 0.0, sq_filtered = 0.0;
  const double d_true = disparity_at(1.0);
  for (int k = 0; k < 200; ++k) {
    const double z = d_true + noise(rng);
    const HeightEstimate e = f.update(k * kDt, true, z, kBf);
    ASSERT_TRUE(e.valid);
    if (k >= 20) {
      sq_raw += std::pow(kBf / z - 1.0, 2);
      sq_filtered += std::pow(e.height_m - 1.0, 2);
    }
  }
  EXPECT_LT(sq_filtered, 0.8 * sq_raw);
}

TEST(HeightFilter, OneBadMatchMovesNothing) {
  HeightFilter f;
  for (int k = 0; k < 50; ++k) f.update(k * kDt, true, disparity_at(1.0), kBf);
  // A disparity near the 0.25 px floor: raw height 26.6 m.
  const HeightEstimate e = f.update(50 * kDt, true, 0.25, kBf);
  EXPECT_TRUE(e.rejected);
  EXPECT_FALSE(e.measured);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.height_m, 1.0, 0.01);
  const HeightEstimate next = f.update(51 * kDt, true, disparity_at(1.0), kBf);
  EXPECT_TRUE(next.measured);
  EXPECT_NEAR(next.height_m, 1.0, 0.01);
}

TEST(HeightFilter, FollowsARealJumpAfterTheRejections) {
  HeightFilterConfig c;
  HeightFilter f(c);
  for (int k = 0; k < 50; ++k) f.update(k * kDt, true, disparity_at(1.0), kBf);
  // The floor drops away by 0.5 m (a table edge): from then on every match says 1.5 m.
  HeightEstimate e;
  int k = 50;
  for (int i = 0; i < c.max_rejections; ++i) e = f.update(k++ * kDt, true, disparity_at(1.5), kBf);
  EXPECT_TRUE(e.measured);
  EXPECT_NEAR(e.height_m, 1.5, 0.01);
}

TEST(HeightFilter, TracksAClimbWithoutRejections) {
  HeightFilter f;
  int rejected = 0;
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    const double h = 0.5 + 0.3 * k * kDt;  // 0.3 m/s, 0.5 m -> 1.7 m
    const HeightEstimate e = f.update(k * kDt, true, disparity_at(h), kBf);
    rejected += e.rejected ? 1 : 0;
    if (k > 10) worst = std::max(worst, std::abs(e.height_m - h) / h);
  }
  EXPECT_EQ(rejected, 0);
  EXPECT_LT(worst, 0.05);
}

TEST(HeightFilter, HoldsWithoutMeasurementsAndSaysWhenItIsOnlyAHold) {
  HeightFilterConfig c;
  HeightFilter f(c);
  for (int k = 0; k < 50; ++k) f.update(k * kDt, true, disparity_at(0.8), kBf);
  HeightEstimate e;
  double std_before = f.update(50 * kDt, true, disparity_at(0.8), kBf).height_std_m;
  int k = 51;
  e = f.update(k++ * kDt, false, 0.0, kBf);
  EXPECT_TRUE(e.valid);  // one frame without a match: still the measured height
  EXPECT_NEAR(e.height_m, 0.8, 1e-9);
  EXPECT_GT(e.height_std_m, std_before);
  for (; k < 51 + 250; ++k) e = f.update(k * kDt, false, 0.0, kBf);  // 10 s without stereo
  EXPECT_FALSE(e.valid);
  EXPECT_TRUE(std::isfinite(e.height_m));  // held, never NaN
  EXPECT_NEAR(e.height_m, 0.8, 1e-9);
  EXPECT_GT(e.height_std_m / e.height_m, c.max_rel_std);
  // After a long hold the gate is wide: the next match is taken.
  e = f.update(k * kDt, true, disparity_at(1.2), kBf);
  EXPECT_TRUE(e.measured);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.height_m, 1.2, 0.05);
}

TEST(HeightFilter, ResetForgetsEverything) {
  HeightFilter f;
  f.update(0.0, true, disparity_at(1.0), kBf);
  f.reset();
  EXPECT_FALSE(f.initialised());
  EXPECT_FALSE(f.update(0.04, false, 0.0, kBf).valid);
}

}  // namespace
}  // namespace edgeflight::edgeflow
