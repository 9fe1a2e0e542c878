// The controller as a whole, driven in simulated time: arming, engaging, reference TTL -> HOVER,
// every failsafe, landing, command acknowledgement, rejection of NaN / stale / out-of-order inputs.
#include <gtest/gtest.h>

#include <cmath>

#include "edgeflight/controller/controller.hpp"
#include "edgeflight/testsupport/expect_invalid.hpp"

namespace ctl = edgeflight::controller;
using Eigen::Vector3d;
using ctl::CommandKind;
using ctl::Mode;
using ctl::FailsafeReason;

namespace {

constexpr std::uint64_t kMs = 1'000'000;

// Feeds IMU (500 Hz), flow (25 Hz) and steps (50 Hz) on one clock; sensor stamps = now.
struct Rig {
  ctl::ControllerConfig config;
  std::unique_ptr<ctl::Controller> c;
  std::uint64_t now = 1'000'000 * kMs;
  bool imu_on = true, flow_on = true;
  float quality = 0.9f;
  bool height_valid = true;
  float height_m = 1.0f;
  float flow_x = 0.f, flow_y = 0.f;
  std::uint32_t cmd_seq = 0, ref_seq = 0;

  explicit Rig(ctl::ControllerConfig cfg = {}) : config(cfg), c(std::make_unique<ctl::Controller>(cfg)) {}

  void run(double seconds) {
    const std::uint64_t end = now + static_cast<std::uint64_t>(seconds * 1e9);
    while (now < end) {
      now += 2 * kMs;
      if (imu_on) {
        ctl::ImuInput imu;
        imu.stamp_ns = now;
        c->on_imu(imu, now);
      }
      if (flow_on && now % (40 * kMs) == 0) {
        ctl::FlowInput f;
        f.source_stamp_ns = now;
        f.flow_x_px = flow_x;
        f.flow_y_px = flow_y;
        f.quality_x = f.quality_y = quality;
        f.height_m = height_m;
        f.height_valid = height_valid;
        f.dt_s = 0.04;
        c->on_flow(f, now);
        c->step(now);
      }
      if (now % (20 * kMs) == 0) c->step(now);
    }
  }
  ctl::CommandResult command(CommandKind k) {
    ctl::CommandInput cmd;
    cmd.seq = ++cmd_seq;
    cmd.stamp_ns = now;
    cmd.kind = static_cast<int>(k);
    return c->on_command(cmd, now);
  }
  ctl::InputStatus reference(const Vector3d& v, double ttl = 0.5) {
    ctl::ReferenceInput r;
    r.seq = ++ref_seq;
    r.stamp_ns = now;
    r.v_B_m_s = v;
    r.ttl_s = ttl;
    return c->on_reference(r, now);
  }
  void fly() {
    run(0.5);
    ASSERT_EQ(command(CommandKind::kArm), ctl::CommandResult::kAccepted);
    ASSERT_EQ(command(CommandKind::kEngage), ctl::CommandResult::kAccepted);
    ASSERT_EQ(c->mode(), Mode::kVelocity);
  }
};

TEST(Controller, ArmRequiresLiveInputs) {
  Rig r;
  r.imu_on = r.flow_on = false;
  r.run(0.2);
  EXPECT_EQ(r.command(CommandKind::kArm), ctl::CommandResult::kUnhealthy);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_EQ(r.command(CommandKind::kEngage), ctl::CommandResult::kNotAllowed);
  r.imu_on = r.flow_on = true;
  r.run(0.3);
  EXPECT_EQ(r.command(CommandKind::kArm), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->mode(), Mode::kArmed);
  EXPECT_EQ(r.c->status(r.now).last_command_seq, r.cmd_seq);
  r.run(0.1);
  EXPECT_TRUE(r.c->setpoint().armed);
  EXPECT_DOUBLE_EQ(r.c->setpoint().height_ref_m, r.config.guidance.hover_height_m);
}

TEST(Controller, EngagedSetpointsAccelerateTowardTheReference) {
  Rig r;
  r.fly();
  r.reference(Vector3d(0.0, 0.5, 0.0));
  r.run(0.1);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
  EXPECT_GT(r.c->setpoint().roll_rad, 0.05);  // right side down: toward +y
  EXPECT_NEAR(r.c->status(r.now).v_ref_B_m_s.y(), 0.5, 1e-12);
  r.reference(Vector3d(-0.4, 0.0, 0.0));
  r.run(0.1);
  EXPECT_GT(r.c->setpoint().pitch_rad, 0.05);  // nose up: toward -x
  EXPECT_NE(r.c->setpoint().source_stamp_ns, 0u);
  // Moving right already faster than wanted (content moving left = -x in the image): roll left.
  r.reference(Vector3d::Zero());
  r.flow_x = -3.f;
  r.run(0.5);
  EXPECT_GT(r.c->estimate().v_B_m_s.y(), 0.5);
  EXPECT_LT(r.c->setpoint().roll_rad, 0.0);
}

TEST(Controller, ReferenceTtlExpiryHovers) {
  Rig r;
  r.fly();
  r.reference(Vector3d(0.3, 0.0, 0.0), 0.5);
  r.run(0.4);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
  r.run(0.2);  // 0.6 s after the last reference
  EXPECT_EQ(r.c->mode(), Mode::kHover);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kReferenceStale);
  EXPECT_EQ(r.c->status(r.now).v_ref_B_m_s, Vector3d::Zero());
  EXPECT_EQ(r.c->counters().link_loss_hovers, 1u);
  // No automatic resume by default; ENGAGE resumes.
  r.reference(Vector3d(0.3, 0.0, 0.0));
  r.run(0.1);
  EXPECT_EQ(r.c->mode(), Mode::kHover);
  EXPECT_EQ(r.command(CommandKind::kEngage), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kNone);
}

TEST(Controller, ResumeOnReferenceWhenConfigured) {
  ctl::ControllerConfig cfg;
  cfg.modes.resume_on_reference = true;
  Rig r(cfg);
  r.fly();
  r.reference(Vector3d(0.3, 0.0, 0.0), 0.3);
  r.run(0.5);
  EXPECT_EQ(r.c->mode(), Mode::kHover);
  r.reference(Vector3d(0.3, 0.0, 0.0), 0.3);
  r.run(0.05);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
}

TEST(Controller, EngageWithoutReferenceHoldsZeroThenHovers) {
  Rig r;
  r.fly();
  r.run(0.5);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
  r.run(0.6);  // engage grace 1 s
  EXPECT_EQ(r.c->mode(), Mode::kHover);
}

TEST(Controller, ExpiredReferencesAreIgnored) {
  Rig r;
  r.fly();
  ctl::ReferenceInput ref;
  ref.seq = 77;
  ref.stamp_ns = r.now;
  ref.v_B_m_s = Vector3d(0.5, 0, 0);
  ref.ttl_s = 0.2;
  ref.age_s = 0.3;  // already older than its TTL when it arrived
  EXPECT_EQ(r.c->on_reference(ref, r.now), ctl::InputStatus::kExpired);
  r.run(0.05);
  EXPECT_EQ(r.c->status(r.now).v_ref_B_m_s, Vector3d::Zero());
  EXPECT_EQ(r.c->counters().reference.dropped, 1u);
}

TEST(Controller, FlowStaleIsFailsafeThatLevelsDescendsAndDisarms) {
  Rig r;
  r.fly();
  r.reference(Vector3d(0.0, 0.5, 0.0), 5.0);
  r.run(0.3);
  EXPECT_GT(std::abs(r.c->setpoint().roll_rad), 0.0);
  r.flow_on = false;
  r.run(0.6);
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kFlowStale);
  EXPECT_EQ(r.c->setpoint().roll_rad, 0.0);
  EXPECT_EQ(r.c->setpoint().pitch_rad, 0.0);
  EXPECT_TRUE(r.c->setpoint().armed);
  const double h0 = r.c->setpoint().height_ref_m;
  r.run(1.0);
  EXPECT_NEAR(r.c->setpoint().height_ref_m, h0 - r.config.modes.failsafe_descent_rate_m_s * 1.0, 0.03);
  EXPECT_EQ(r.command(CommandKind::kEngage), ctl::CommandResult::kUnhealthy);  // latched
  r.run(10.0);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_FALSE(r.c->setpoint().armed);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kFlowStale);  // kept visible after the landing
  EXPECT_EQ(r.c->counters().failsafes, 1u);
}

TEST(Controller, ImuStaleIsFailsafe) {
  Rig r;
  r.fly();
  r.imu_on = false;
  r.run(0.3);
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kImuStale);
  // Recovery: inputs healthy again and the operator re-engages.
  r.imu_on = true;
  r.run(0.3);
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe);
  EXPECT_EQ(r.command(CommandKind::kEngage), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
}

TEST(Controller, LowQualityForTooLongIsFailsafe) {
  Rig r;
  r.fly();
  r.reference(Vector3d::Zero(), 5.0);
  r.quality = 0.05f;
  r.run(0.8);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);  // not yet (1 s)
  r.run(0.4);
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kLowQuality);
}

TEST(Controller, HeightInvalidForTooLongIsFailsafe) {
  Rig r;
  r.fly();
  r.reference(Vector3d::Zero(), 5.0);
  r.height_valid = false;
  r.run(1.5);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
  EXPECT_EQ(r.c->estimate().height_source, ctl::HeightSource::kSetpoint);
  r.run(0.7);
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kHeightInvalid);
}

TEST(Controller, LandDescendsAndDisarmsOnLowStereoHeight) {
  Rig r;
  r.fly();
  EXPECT_EQ(r.command(CommandKind::kLand), ctl::CommandResult::kAccepted);
  r.run(1.0);
  EXPECT_EQ(r.c->mode(), Mode::kLanding);
  EXPECT_NEAR(r.c->setpoint().height_ref_m, 1.0 - 0.3, 0.03);
  r.height_m = 0.2f;  // below land_disarm_height_m
  r.run(0.1);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kNone);
}

TEST(Controller, HoverAndDisarmCommands) {
  Rig r;
  r.fly();
  EXPECT_EQ(r.command(CommandKind::kHover), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->mode(), Mode::kHover);
  r.reference(Vector3d(0.5, 0, 0));
  r.run(0.1);
  EXPECT_EQ(r.c->status(r.now).v_ref_B_m_s, Vector3d::Zero());  // references ignored in HOVER
  EXPECT_EQ(r.command(CommandKind::kDisarm), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_EQ(r.c->status(r.now).last_command_seq, r.cmd_seq);
}

TEST(Controller, BadCommandsAreRejectedAndNotAcknowledged) {
  Rig r;
  r.run(0.5);
  ctl::CommandInput cmd;
  cmd.seq = 10;
  cmd.stamp_ns = r.now;
  cmd.kind = 42;
  ctl::InputStatus why{};
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kInvalid);
  EXPECT_EQ(why, ctl::InputStatus::kOutOfRange);
  cmd.kind = static_cast<int>(CommandKind::kArm);
  cmd.age_s = 10.0;
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kInvalid);
  EXPECT_EQ(why, ctl::InputStatus::kExpired);
  cmd.age_s = NAN;
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kInvalid);
  EXPECT_EQ(why, ctl::InputStatus::kNonFinite);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_FALSE(r.c->status(r.now).any_command_accepted);
  cmd.age_s = 0.0;
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kInvalid);  // re-delivery
  EXPECT_EQ(why, ctl::InputStatus::kDuplicate);
  EXPECT_EQ(r.c->status(r.now).last_command_seq, 10u);
  EXPECT_EQ(r.c->counters().command_invalid, 4u);
}

TEST(Controller, NanAndOutOfOrderInputsAreRejectedAndNeverPropagate) {
  Rig r;
  r.fly();
  r.reference(Vector3d(0.2, 0.2, 0.0), 5.0);
  r.run(0.2);
  const auto before = r.c->counters();
  ctl::FlowInput f;
  f.source_stamp_ns = r.now + 1;
  f.flow_x_px = NAN;
  f.quality_x = f.quality_y = 1.f;
  f.dt_s = 0.04;
  f.height_valid = true;
  f.height_m = 1.f;
  EXPECT_EQ(r.c->on_flow(f, r.now), ctl::InputStatus::kNonFinite);
  f.flow_x_px = 0.f;
  f.height_m = INFINITY;
  EXPECT_EQ(r.c->on_flow(f, r.now), ctl::InputStatus::kNonFinite);
  f.height_m = 1.f;
  f.quality_x = 7.f;
  EXPECT_EQ(r.c->on_flow(f, r.now), ctl::InputStatus::kOutOfRange);
  f.quality_x = 1.f;
  f.source_stamp_ns = r.now - 100 * kMs;
  EXPECT_EQ(r.c->on_flow(f, r.now), ctl::InputStatus::kOutOfOrder);
  ctl::ImuInput imu;
  imu.stamp_ns = r.now + 1;
  imu.w_B_rad_s = Vector3d(NAN, 0, 0);
  EXPECT_EQ(r.c->on_imu(imu, r.now), ctl::InputStatus::kNonFinite);
  imu.w_B_rad_s.setZero();
  imu.stamp_ns = r.now - 10 * kMs;
  EXPECT_EQ(r.c->on_imu(imu, r.now), ctl::InputStatus::kOutOfOrder);
  ctl::ReferenceInput ref;
  ref.seq = 999;
  ref.stamp_ns = r.now;
  ref.v_B_m_s = Vector3d(NAN, 0, 0);
  ref.ttl_s = 1.0;
  EXPECT_EQ(r.c->on_reference(ref, r.now), ctl::InputStatus::kNonFinite);
  ref.v_B_m_s.setZero();
  ref.ttl_s = -1.0;
  EXPECT_EQ(r.c->on_reference(ref, r.now), ctl::InputStatus::kOutOfRange);
  const auto& after = r.c->counters();
  EXPECT_EQ(after.flow.malformed - before.flow.malformed, 3u);
  EXPECT_EQ(after.flow.dropped - before.flow.dropped, 1u);
  EXPECT_EQ(after.imu.malformed - before.imu.malformed, 1u);
  EXPECT_EQ(after.imu.dropped - before.imu.dropped, 1u);
  EXPECT_EQ(after.reference.malformed - before.reference.malformed, 2u);
  const auto& sp = r.c->step(r.now);
  EXPECT_TRUE(std::isfinite(sp.roll_rad) && std::isfinite(sp.pitch_rad) && std::isfinite(sp.height_ref_m));
  EXPECT_TRUE(r.c->estimate().v_B_m_s.allFinite());
  EXPECT_NEAR(r.c->status(r.now).v_ref_B_m_s.x(), 0.2, 1e-12);  // the bad reference changed nothing
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
}

TEST(Controller, FlowResultWaitsForTheImuToCoverItsFrame) {
  ctl::Controller c(ctl::ControllerConfig{});  // gyro.max_wait_s 0.03
  const std::uint64_t t0 = 5'000 * kMs;
  auto imu_at = [&](std::uint64_t t) {
    ctl::ImuInput imu;
    imu.stamp_ns = t;
    imu.w_B_rad_s = Vector3d(0.5, 0, 0);
    return c.on_imu(imu, t);
  };
  auto flow_at = [&](std::uint64_t stamp, std::uint64_t now) {
    ctl::FlowInput f;
    f.source_stamp_ns = stamp;
    f.quality_x = f.quality_y = 0.9f;
    f.height_valid = true;
    f.height_m = 1.f;
    f.dt_s = 0.04;
    return c.on_flow(f, now);
  };
  for (std::uint64_t t = t0; t <= t0 + 100 * kMs; t += 2 * kMs) imu_at(t);
  // Frame at +120 ms arrives when the IMU has only reached +100 ms: it waits.
  EXPECT_EQ(flow_at(t0 + 120 * kMs, t0 + 121 * kMs), ctl::InputStatus::kAccepted);
  EXPECT_TRUE(c.flow_pending());
  EXPECT_EQ(c.estimate_count(), 0u);
  for (std::uint64_t t = t0 + 102 * kMs; t < t0 + 120 * kMs; t += 2 * kMs) imu_at(t);
  EXPECT_EQ(c.estimate_count(), 0u);
  imu_at(t0 + 120 * kMs);  // covered now
  EXPECT_FALSE(c.flow_pending());
  EXPECT_EQ(c.estimate_count(), 1u);
  EXPECT_TRUE(c.estimate().rotation_valid);
  // Roll 0.5 rad/s over 40 ms -> content toward +x by k_x * 0.02.
  EXPECT_NEAR(c.estimate().flow_rot_px.x(), 0.02 * 128 / c.config().camera.fov_x_rad, 1e-6);
  // The IMU stops: the next frame waits max_wait_s, then goes without de-rotation (too far
  // beyond the newest sample to hold its rate).
  EXPECT_EQ(flow_at(t0 + 160 * kMs, t0 + 161 * kMs), ctl::InputStatus::kAccepted);
  c.step(t0 + 180 * kMs);
  EXPECT_EQ(c.estimate_count(), 1u);
  c.step(t0 + 192 * kMs);
  EXPECT_EQ(c.estimate_count(), 2u);
  EXPECT_FALSE(c.estimate().rotation_valid);
  EXPECT_EQ(c.counters().rotation_invalid, 1u);
  // A newer frame releases a waiting one at once, in order.
  EXPECT_EQ(flow_at(t0 + 200 * kMs, t0 + 201 * kMs), ctl::InputStatus::kAccepted);
  EXPECT_EQ(flow_at(t0 + 240 * kMs, t0 + 202 * kMs), ctl::InputStatus::kAccepted);
  EXPECT_EQ(c.estimate_count(), 3u);
  EXPECT_EQ(c.estimate().source_stamp_ns, t0 + 200 * kMs);
  EXPECT_TRUE(c.flow_pending());
}

TEST(Controller, ConfigValidationRejectsBadValues) {
  ctl::ControllerConfig cfg;
  cfg.guidance.hover_height_m = 10.0;  // above max_height_ref_m
  EXPECT_THROW(ctl::Controller c(cfg), std::invalid_argument);
  cfg = {};
  cfg.modes.flow_timeout_s = -1.0;
  expect_invalid_naming([&] { cfg.validate(); }, "modes.flow_timeout_s: value -1");
}

}  // namespace
