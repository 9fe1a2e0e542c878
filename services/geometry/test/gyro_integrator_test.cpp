// Gyro integration between frame stamps: exact for piecewise-linear rates, interpolation at
// straddling samples, extrapolation limits, gaps, ring overflow, bad samples.
#include <gtest/gtest.h>

#include <cmath>

#include "edgeflight/geometry/gyro_integrator.hpp"
#include "edgeflight/testsupport/expect_invalid.hpp"

namespace ctl = edgeflight::geometry;
using Eigen::Vector3d;

namespace {

constexpr std::uint64_t kT0 = 1'700'000'000'000'000'000ull;  // realistic epoch stamps
constexpr std::uint64_t kImuPeriod = 2'000'000;              // 500 Hz

ctl::GyroIntegrator filled(const std::function<Vector3d(double)>& w, double duration_s, std::uint64_t phase_ns = 0) {
  ctl::GyroIntegrator g(ctl::GyroConfig{});
  for (std::uint64_t t = kT0 + phase_ns; t <= kT0 + static_cast<std::uint64_t>(duration_s * 1e9); t += kImuPeriod) {
    EXPECT_EQ(g.push(t, w(static_cast<double>(t - kT0) * 1e-9)), ctl::GyroIntegrator::PushStatus::kAccepted);
  }
  return g;
}

TEST(GyroIntegrator, ConstantRate) {
  const Vector3d w(0.3, -0.2, 1.0);
  auto g = filled([&](double) { return w; }, 1.0);
  const auto r = g.integrate(kT0 + 100'000'000, kT0 + 140'000'000);
  ASSERT_TRUE(r.valid()) << ctl::to_string(r.status);
  EXPECT_NEAR(r.dtheta_B_rad.x(), 0.3 * 0.04, 1e-12);
  EXPECT_NEAR(r.dtheta_B_rad.y(), -0.2 * 0.04, 1e-12);
  EXPECT_NEAR(r.dtheta_B_rad.z(), 1.0 * 0.04, 1e-12);
}

TEST(GyroIntegrator, LinearRateIsExactAcrossStraddlingSamples) {
  // w(t) = a + b t: the trapezoid on interpolated end values is exact; interval ends are
  // deliberately not on sample instants (0.5 ms and 1.3 ms into a 2 ms period).
  auto w = [](double t) { return Vector3d(1.0 + 2.0 * t, -0.5 * t, 0.25); };
  auto g = filled(w, 1.0, 700'000);
  const double a = 0.1005, b = 0.3413;
  const auto r = g.integrate(kT0 + static_cast<std::uint64_t>(a * 1e9), kT0 + static_cast<std::uint64_t>(b * 1e9));
  ASSERT_TRUE(r.valid());
  EXPECT_NEAR(r.dtheta_B_rad.x(), (b - a) + (b * b - a * a), 1e-9);
  EXPECT_NEAR(r.dtheta_B_rad.y(), -0.25 * (b * b - a * a), 1e-9);
  EXPECT_NEAR(r.dtheta_B_rad.z(), 0.25 * (b - a), 1e-9);
}

TEST(GyroIntegrator, SinusoidMatchesAnalyticIntegral) {
  const double f = 3.0, amp = 2.0;
  auto w = [&](double t) { return Vector3d(amp * std::sin(2 * M_PI * f * t), 0.0, 0.0); };
  auto g = filled(w, 1.0);
  const double a = 0.2, b = 0.24;
  const auto r = g.integrate(kT0 + 200'000'000, kT0 + 240'000'000);
  ASSERT_TRUE(r.valid());
  const double exact = amp / (2 * M_PI * f) * (std::cos(2 * M_PI * f * a) - std::cos(2 * M_PI * f * b));
  // Trapezoid error bound: (b - a) h^2 / 12 * max|w''| with h = 2 ms.
  const double bound = (b - a) * 0.002 * 0.002 / 12.0 * amp * std::pow(2 * M_PI * f, 2);
  EXPECT_NEAR(r.dtheta_B_rad.x(), exact, bound);
}

TEST(GyroIntegrator, EndsOutsideTheBufferWithinExtrapolationHoldTheNearestRate) {
  ctl::GyroConfig c;
  c.max_extrapolation_s = 0.01;
  ctl::GyroIntegrator g(c);
  for (int i = 0; i <= 20; ++i) g.push(kT0 + i * kImuPeriod, Vector3d(1.0, 0.0, 0.0));
  // Newest sample at 40 ms; a frame stamped at 45 ms is still covered by holding the last rate.
  auto r = g.integrate(kT0 + 5'000'000, kT0 + 45'000'000);
  ASSERT_TRUE(r.valid());
  EXPECT_NEAR(r.dtheta_B_rad.x(), 0.040, 1e-12);
  // 60 ms is 20 ms beyond the newest sample: not covered.
  r = g.integrate(kT0 + 5'000'000, kT0 + 60'000'000);
  EXPECT_EQ(r.status, ctl::GyroIntegrator::Status::kNotCovered);
  r = g.integrate(kT0 - 30'000'000, kT0 + 20'000'000);
  EXPECT_EQ(r.status, ctl::GyroIntegrator::Status::kNotCovered);
}

TEST(GyroIntegrator, GapInsideIntervalIsInvalid) {
  ctl::GyroIntegrator g(ctl::GyroConfig{});  // max_gap 20 ms
  for (int i = 0; i <= 10; ++i) g.push(kT0 + i * kImuPeriod, Vector3d::Ones());
  for (int i = 30; i <= 60; ++i) g.push(kT0 + i * kImuPeriod, Vector3d::Ones());  // 40 ms hole
  EXPECT_EQ(g.integrate(kT0 + 2'000'000, kT0 + 100'000'000).status, ctl::GyroIntegrator::Status::kGap);
  // An interval entirely after the hole is fine.
  EXPECT_TRUE(g.integrate(kT0 + 62'000'000, kT0 + 100'000'000).valid());
}

TEST(GyroIntegrator, RejectsBadSamplesAndIntervals) {
  ctl::GyroIntegrator g(ctl::GyroConfig{});
  EXPECT_EQ(g.integrate(kT0, kT0 + 1).status, ctl::GyroIntegrator::Status::kNoData);
  EXPECT_EQ(g.push(kT0, Vector3d(NAN, 0, 0)), ctl::GyroIntegrator::PushStatus::kNonFinite);
  EXPECT_EQ(g.push(kT0, Vector3d(0, INFINITY, 0)), ctl::GyroIntegrator::PushStatus::kNonFinite);
  EXPECT_EQ(g.push(kT0, Vector3d::Zero()), ctl::GyroIntegrator::PushStatus::kAccepted);
  EXPECT_EQ(g.push(kT0, Vector3d::Zero()), ctl::GyroIntegrator::PushStatus::kOutOfOrder);
  EXPECT_EQ(g.push(kT0 - 5, Vector3d::Zero()), ctl::GyroIntegrator::PushStatus::kOutOfOrder);
  EXPECT_EQ(g.size(), 1);
  EXPECT_EQ(g.integrate(kT0 + 10, kT0 + 10).status, ctl::GyroIntegrator::Status::kBadInterval);
  EXPECT_EQ(g.integrate(kT0 + 10, kT0 + 5).status, ctl::GyroIntegrator::Status::kBadInterval);
}

TEST(GyroIntegrator, RingOverflowKeepsTheNewestSamples) {
  ctl::GyroConfig c;
  c.buffer_size = 50;  // 100 ms at 500 Hz
  ctl::GyroIntegrator g(c);
  for (int i = 0; i < 500; ++i) g.push(kT0 + i * kImuPeriod, Vector3d(0.0, 0.0, i < 450 ? 0.0 : 2.0));
  EXPECT_EQ(g.size(), 50);
  EXPECT_EQ(g.newest_stamp_ns(), kT0 + 499 * kImuPeriod);
  EXPECT_EQ(g.integrate(kT0 + 100 * kImuPeriod, kT0 + 499 * kImuPeriod).status,
            ctl::GyroIntegrator::Status::kNotCovered);
  const auto r = g.integrate(kT0 + 460 * kImuPeriod, kT0 + 480 * kImuPeriod);
  ASSERT_TRUE(r.valid());
  EXPECT_NEAR(r.dtheta_B_rad.z(), 2.0 * 0.040, 1e-12);
}

TEST(GyroIntegrator, ConfigValidationNamesTheKey) {
  ctl::GyroConfig c;
  c.buffer_size = 0;
  expect_invalid_naming([&] { c.validate(); }, "buffer_size: value 0 outside allowed range [2, 100000]");
}

TEST(CoverageWait, CountsRunningTimeAndAtMostOneStepPerStall) {
  constexpr std::uint64_t kMs = 1'000'000;
  ctl::CoverageWait w(30 * kMs, 4 * kMs);  // 30 ms, looks every 2 ms, a longer gap is a stall
  EXPECT_FALSE(w.expired(kT0));            // not waiting
  w.start(kT0);
  std::uint64_t t = kT0;
  for (int i = 0; i < 14; ++i) EXPECT_FALSE(w.expired(t += 2 * kMs)) << i;  // 28 ms
  EXPECT_TRUE(w.expired(t += 2 * kMs));                                     // 30 ms
  // A 100 ms stall right after the start counts as one 4 ms step: 13 more looks are needed.
  w.start(t);
  EXPECT_FALSE(w.expired(t += 100 * kMs));
  for (int i = 0; i < 12; ++i) EXPECT_FALSE(w.expired(t += 2 * kMs)) << i;  // 4 + 24 ms
  EXPECT_TRUE(w.expired(t += 2 * kMs));
  // Looks in between (every IMU sample) do not count twice, and a clock that goes back adds nothing.
  w.start(t);
  for (int i = 0; i < 29; ++i) EXPECT_FALSE(w.expired(t += kMs / 2 + kMs / 2)) << i;
  EXPECT_FALSE(w.expired(t - 5 * kMs));
  EXPECT_TRUE(w.expired(t + kMs));
  w.stop();
  EXPECT_FALSE(w.expired(t + 100 * kMs));
}

}  // namespace
