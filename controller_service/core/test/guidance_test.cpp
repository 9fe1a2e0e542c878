// Guidance PI: signs, step response on a double-integrator vehicle with an attitude lag,
// tilt limits and anti-windup.
#include <gtest/gtest.h>

#include <cmath>

#include "edgeflight/controller/guidance.hpp"

namespace ctl = edgeflight::controller;
using Eigen::Vector2d;

namespace {

// Horizontal point mass whose tilt follows the set-point as a first-order lag (time constant
// tau), accelerating with a_x = -g tan(pitch), a_y = g tan(roll). Returns the velocity history.
struct Vehicle {
  double tau_s = 0.05;
  double roll = 0, pitch = 0;
  Vector2d v = Vector2d::Zero();
  void step(const ctl::Guidance::Output& u, double dt, double g) {
    roll += (u.roll_rad - roll) * dt / tau_s;
    pitch += (u.pitch_rad - pitch) * dt / tau_s;
    v += Vector2d(-g * std::tan(pitch), g * std::tan(roll)) * dt;
  }
};

TEST(Guidance, SignsAccelerateTowardTheReference) {
  ctl::Guidance g(ctl::GuidanceConfig{});
  auto out = g.update(Vector2d(0.5, 0.0), Vector2d::Zero(), 0.02);
  EXPECT_LT(out.pitch_rad, 0.0);  // nose down to go forward
  EXPECT_NEAR(out.roll_rad, 0.0, 1e-12);
  g.reset();
  out = g.update(Vector2d(0.0, 0.5), Vector2d::Zero(), 0.02);
  EXPECT_GT(out.roll_rad, 0.0);   // right side down to go right
  g.reset();
  out = g.update(Vector2d(0.0, -0.5), Vector2d::Zero(), 0.02);
  EXPECT_LT(out.roll_rad, 0.0);
}

TEST(Guidance, StepResponseConvergesWithSmallOvershoot) {
  const ctl::GuidanceConfig c;
  ctl::Guidance g(c);
  Vehicle veh;
  const double dt = 0.02;
  double peak = 0.0;
  for (int k = 0; k < 1000; ++k) {  // 20 s
    const auto out = g.update(Vector2d(0.5, -0.5), veh.v, dt);
    veh.step(out, dt, c.gravity_m_s2);
    peak = std::max(peak, veh.v.x());
  }
  EXPECT_NEAR(veh.v.x(), 0.5, 0.01);
  EXPECT_NEAR(veh.v.y(), -0.5, 0.01);
  EXPECT_LT(peak, 0.5 * 1.10) << "overshoot beyond 10 %";
}

TEST(Guidance, DisturbanceIsRejectedByTheIntegrator) {
  const ctl::GuidanceConfig c;
  ctl::Guidance g(c);
  Vehicle veh;
  const double dt = 0.02;
  for (int k = 0; k < 2000; ++k) {
    const auto out = g.update(Vector2d(0.0, 0.3), veh.v, dt);
    veh.step(out, dt, c.gravity_m_s2);
    veh.v.y() -= 0.8 * dt;  // constant wind push toward -y
  }
  EXPECT_NEAR(veh.v.y(), 0.3, 0.01);
}

TEST(Guidance, TiltIsLimited) {
  ctl::GuidanceConfig c;
  c.max_tilt_rad = 0.2;
  ctl::Guidance g(c);
  const auto out = g.update(Vector2d(1.0, -1.0), Vector2d(-5.0, 5.0), 0.02);
  EXPECT_NEAR(out.pitch_rad, -0.2, 1e-12);
  EXPECT_NEAR(out.roll_rad, -0.2, 1e-12);
  EXPECT_TRUE(out.saturated_x);
  EXPECT_TRUE(out.saturated_y);
}

TEST(Guidance, AntiWindupFreezesTheIntegratorWhileSaturated) {
  ctl::GuidanceConfig c;
  c.max_tilt_rad = 0.05;  // weak vehicle: saturates for a long time
  c.ki_per_s2 = 1.0;
  ctl::Guidance g(c);
  Vehicle veh;
  const double dt = 0.02;
  double peak = 0.0;
  bool was_saturated = false;
  for (int k = 0; k < 3000; ++k) {
    const auto out = g.update(Vector2d(1.0, 0.0), veh.v, dt);
    if (out.saturated_x) {
      was_saturated = true;
      EXPECT_NEAR(g.integral_m_s2().x(), 0.0, 1e-9) << "integrated against the limit at step " << k;
    }
    veh.step(out, dt, c.gravity_m_s2);
    peak = std::max(peak, veh.v.x());
  }
  EXPECT_TRUE(was_saturated);
  EXPECT_NEAR(veh.v.x(), 1.0, 0.01);
  EXPECT_LT(peak, 1.10);
  // The integrator is clamped even when the output is not saturated (slow error).
  ctl::GuidanceConfig c2;
  c2.kp_per_s = 0.0;
  c2.max_integral_m_s2 = 0.5;
  ctl::Guidance g2(c2);
  for (int k = 0; k < 1000; ++k) g2.update(Vector2d(0.1, 0.0), Vector2d::Zero(), dt);
  EXPECT_NEAR(g2.integral_m_s2().x(), 0.5, 1e-12);
}

TEST(Guidance, NonFiniteInputsKeepTheLastOutput) {
  ctl::Guidance g(ctl::GuidanceConfig{});
  const auto a = g.update(Vector2d(0.3, 0.0), Vector2d::Zero(), 0.02);
  const auto b = g.update(Vector2d(NAN, 0.0), Vector2d::Zero(), 0.02);
  EXPECT_EQ(a.pitch_rad, b.pitch_rad);
  EXPECT_TRUE(std::isfinite(b.roll_rad));
}

}  // namespace
