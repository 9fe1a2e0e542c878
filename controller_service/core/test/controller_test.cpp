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
  std::string issuer = "gs1";  // the ground station in control (taken at construction)
  float div = 0.f;             // divergence per frame (vertical motion)

  explicit Rig(ctl::ControllerConfig cfg = {}) : config(cfg), c(std::make_unique<ctl::Controller>(cfg)) {
    EXPECT_EQ(command(CommandKind::kTakeControl), ctl::CommandResult::kAccepted);
  }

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
        f.div_x = f.div_y = div;
        f.rotation.valid = true;  // level, as the (zero) IMU rates say
        c->on_flow(f, now);
        c->step(now);
      }
      if (now % (20 * kMs) == 0) c->step(now);
    }
  }
  ctl::CommandResult command(CommandKind k, const std::string& from = {}) {
    ctl::CommandInput cmd;
    cmd.seq = ++cmd_seq;
    cmd.stamp_ns = now;
    cmd.kind = static_cast<int>(k);
    cmd.issuer = from.empty() ? issuer : from;
    return c->on_command(cmd, now);
  }
  ctl::InputStatus reference(const Vector3d& v, double ttl = 0.5, const std::string& from = {}, double age_s = 0.0) {
    ctl::ReferenceInput r;
    r.seq = ++ref_seq;
    r.stamp_ns = now + static_cast<std::uint64_t>(std::max(-age_s, 0.0) * 1e9);
    r.v_B_m_s = v;
    r.ttl_s = ttl;
    r.age_s = age_s;
    r.issuer = from.empty() ? issuer : from;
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
  ref.issuer = r.issuer;
  EXPECT_EQ(r.c->on_reference(ref, r.now), ctl::InputStatus::kExpired);
  r.run(0.05);
  EXPECT_EQ(r.c->status(r.now).v_ref_B_m_s, Vector3d::Zero());
  EXPECT_EQ(r.c->counters().reference.dropped, 1u);
}

TEST(Controller, FlowStaleIsFailsafeThatLevelsAndDescendsButNeverDisarmsBlind) {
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
  // Without flow there is no stereo height and no vertical velocity: touchdown cannot be
  // confirmed, so the vehicle stays armed with the height reference at 0 ...
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe);
  EXPECT_TRUE(r.c->setpoint().armed);
  EXPECT_EQ(r.c->setpoint().height_ref_m, 0.0);
  // ... until the holder disarms (accepted: the descent has ended) or touchdown is seen.
  EXPECT_EQ(r.command(CommandKind::kDisarm), ctl::CommandResult::kAccepted);
  EXPECT_FALSE(r.c->step(r.now).armed);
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

TEST(Controller, LandDisarmsOnlyAtConfirmedTouchdown) {
  Rig r;
  r.fly();
  EXPECT_EQ(r.command(CommandKind::kLand), ctl::CommandResult::kAccepted);
  r.run(1.0);
  EXPECT_EQ(r.c->mode(), Mode::kLanding);
  EXPECT_NEAR(r.c->setpoint().height_ref_m, 1.0 - 0.3, 0.03);
  r.height_m = 0.2f;  // below land_disarm_height_m, but the descent has not reached the ground
  r.run(0.5);
  EXPECT_EQ(r.c->mode(), Mode::kLanding) << "one low stereo height is no touchdown";
  EXPECT_EQ(r.command(CommandKind::kDisarm), ctl::CommandResult::kNotAllowed);
  r.div = 0.04f;  // v_z = Z div / dt = 0.2 m/s down: still moving
  r.run(4.0);     // reference at 0 since 2.2 s, idle since 1.2 s
  EXPECT_EQ(r.c->setpoint().height_ref_m, 0.0);
  EXPECT_EQ(r.c->mode(), Mode::kLanding) << "vertical motion is no touchdown";
  EXPECT_FALSE(r.c->status(r.now).touchdown);
  r.div = 0.f;
  r.run(0.8);
  EXPECT_EQ(r.c->mode(), Mode::kLanding) << "touchdown needs touchdown_confirm_s";
  r.run(0.4);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kNone);
}

TEST(Controller, ACredibleHighStereoHeightCancelsTouchdown) {
  Rig r;
  r.fly();
  r.command(CommandKind::kLand);
  r.run(1.0);
  r.height_m = 0.2f;  // one low sample on the way down ...
  r.run(0.04);
  r.height_m = 0.6f;  // ... then well matched frames at 0.6 m: the altitude loop does not follow
  r.run(6.0);
  EXPECT_EQ(r.c->setpoint().height_ref_m, 0.0);
  EXPECT_EQ(r.c->mode(), Mode::kLanding) << "disarmed at a measured 0.6 m";
  // The same heights at quality 0 (cameras pressed onto the ground) do not count as "up".
  r.height_m = 0.2f;
  r.run(0.1);
  r.height_m = 3.0f;
  r.quality = 0.f;
  r.run(2.5);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
}

TEST(Controller, LowStereoHeightAloneNeverDisarmsAFailsafe) {
  Rig r;
  r.fly();
  r.imu_on = false;  // FAILSAFE (IMU stale): blind descent
  r.run(0.5);
  ASSERT_EQ(r.c->mode(), Mode::kFailsafe);
  r.height_m = 0.17f;
  r.run(0.1);
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe);
  r.height_m = 1.0f;
  r.run(5.0);  // reference at 0, but the stereo height says 1 m: not on the ground
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe);
}

TEST(Controller, HoverAndDisarmCommands) {
  Rig r;
  r.fly();
  EXPECT_EQ(r.command(CommandKind::kHover), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->mode(), Mode::kHover);
  r.reference(Vector3d(0.5, 0, 0));
  r.run(0.1);
  EXPECT_EQ(r.c->status(r.now).v_ref_B_m_s, Vector3d::Zero());  // references ignored in HOVER
  EXPECT_EQ(r.command(CommandKind::kDisarm), ctl::CommandResult::kNotAllowed) << "DISARM in the air";
  EXPECT_EQ(r.c->mode(), Mode::kHover);
  auto st = r.c->status(r.now);
  EXPECT_EQ(st.last_command_seq, r.cmd_seq);
  EXPECT_EQ(st.last_command_result, ctl::CommandResult::kNotAllowed);
  EXPECT_NE(std::string(st.last_command_reason).find("KILL"), std::string::npos) << st.last_command_reason;
  EXPECT_EQ(r.command(CommandKind::kKill), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kCommanded);
  EXPECT_FALSE(r.c->step(r.now).armed);
  st = r.c->status(r.now);
  EXPECT_EQ(st.last_command_seq, r.cmd_seq);
  EXPECT_EQ(st.last_command_result, ctl::CommandResult::kAccepted);
  // ARMED in the air (ARM takes off) refuses DISARM too; on the ground it is fine.
  r.run(0.3);
  EXPECT_EQ(r.command(CommandKind::kArm), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.command(CommandKind::kDisarm), ctl::CommandResult::kNotAllowed);
  r.quality = 0.f;
  r.height_m = 0.02f;
  r.run(0.6);  // no credible stereo height for longer than flow_timeout_s
  EXPECT_EQ(r.command(CommandKind::kDisarm), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
}

TEST(Controller, BadCommandsAreRejectedAndNotAcknowledged) {
  Rig r;
  r.run(0.5);
  ctl::CommandInput cmd;
  cmd.seq = 10;
  cmd.stamp_ns = r.now;
  cmd.kind = 42;
  cmd.issuer = r.issuer;
  ctl::InputStatus why{};
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kInvalid);
  EXPECT_EQ(why, ctl::InputStatus::kOutOfRange);
  cmd.kind = static_cast<int>(CommandKind::kArm);
  cmd.seq = 11;  // each a new command: a refused one is acknowledged, so its seq is used up
  cmd.age_s = 10.0;
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kInvalid);
  EXPECT_EQ(why, ctl::InputStatus::kExpired);
  cmd.seq = 12;
  cmd.age_s = NAN;
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kInvalid);
  EXPECT_EQ(why, ctl::InputStatus::kNonFinite);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_EQ(r.c->status(r.now).last_command_result, ctl::CommandResult::kInvalid);  // acknowledged as refused
  EXPECT_EQ(r.c->status(r.now).commands_refused, 3u);
  EXPECT_EQ(r.c->status(r.now).last_command_seq, 12u);
  cmd.seq = 13;
  cmd.age_s = 0.0;
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->on_command(cmd, r.now, &why), ctl::CommandResult::kInvalid);  // re-delivery
  EXPECT_EQ(why, ctl::InputStatus::kDuplicate);
  EXPECT_EQ(r.c->status(r.now).last_command_seq, 13u);
  EXPECT_EQ(r.c->status(r.now).last_command_result, ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->counters().command_invalid, 4u);
  EXPECT_EQ(r.c->status(r.now).commands_refused, 3u) << "a re-delivery is no refusal";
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

// The rotation to remove comes with the flow result (edgeflow_service integrated the gyro over
// the frames it compared): the controller applies it at once, whatever its own IMU input says.
struct PublishedRotation : ::testing::Test {
  ctl::Controller c{ctl::ControllerConfig{}};
  const std::uint64_t t0 = 5'000 * kMs;
  const double kx = 128.0 / c.config().camera.fov_x_rad;  // px per rad about x_B (image x)
  const double ky = 96.0 / c.config().camera.fov_y_rad;

  ctl::FlowInput flow(std::uint64_t stamp, float fx, float fy) const {
    ctl::FlowInput f;
    f.source_stamp_ns = stamp;
    f.flow_x_px = fx;
    f.flow_y_px = fy;
    f.quality_x = f.quality_y = 0.9f;
    f.height_valid = true;
    f.height_m = 1.f;
    f.dt_s = 0.04;
    return f;
  }
};

TEST_F(PublishedRotation, IsRemovedPerAxisOverItsOwnHorizonWithoutWaitingForTheImu) {
  // The IMU stopped well before the frame and says the vehicle is still: a controller that waited
  // for it or integrated it would hold the result or remove nothing.
  ctl::ImuInput imu;
  imu.stamp_ns = t0 - 200 * kMs;
  ASSERT_EQ(c.on_imu(imu, t0 - 200 * kMs), ctl::InputStatus::kAccepted);
  // Roll 0.03 rad over x's 3-frame horizon, pitch 0.02 rad over y's 2 frames: per frame the
  // content moves k_x * 0.01 along x and k_y * 0.01 along y, and that is all the flow there is.
  const Vector3d roll(0.03, 0.0, 0.0), pitch(0.0, 0.02, 0.0);
  const double rot_x_px = c.camera().rotational_flow_px(roll).x() / 3;
  const double rot_y_px = c.camera().rotational_flow_px(pitch).y() / 2;
  ASSERT_NEAR(std::abs(rot_x_px), kx * 0.01, 1e-9);
  ASSERT_NEAR(std::abs(rot_y_px), ky * 0.01, 1e-9);
  auto f = flow(t0, static_cast<float>(rot_x_px), static_cast<float>(rot_y_px));
  f.horizon_x = 3;
  f.horizon_y = 2;
  f.rotation.valid = true;
  f.rotation.dtheta_x_B_rad = roll;
  f.rotation.dtheta_y_B_rad = pitch;
  ASSERT_EQ(c.on_flow(f, t0 + kMs), ctl::InputStatus::kAccepted);
  ASSERT_EQ(c.estimate_count(), 1u) << "processed on arrival";
  const auto& e = c.estimate();
  EXPECT_TRUE(e.rotation_valid);
  EXPECT_NEAR(e.flow_rot_px.x(), rot_x_px, 1e-6);
  EXPECT_NEAR(e.flow_rot_px.y(), rot_y_px, 1e-6);
  EXPECT_NEAR(e.flow_trans_px.norm(), 0.0, 1e-5) << "pure rotation: nothing left to be velocity";
  EXPECT_TRUE(e.measured_x_C && e.measured_y_C);
  EXPECT_NEAR(e.v_raw_B_m_s.norm(), 0.0, 1e-4);
}

TEST_F(PublishedRotation, InvalidRotationIsNoMeasurementAndNonFiniteIsMalformed) {
  auto f = flow(t0, 2.f, 0.f);  // rotation.valid false: edgeflow_service had no gyro coverage
  ASSERT_EQ(c.on_flow(f, t0), ctl::InputStatus::kAccepted);
  EXPECT_EQ(c.estimate_count(), 1u);
  EXPECT_FALSE(c.estimate().rotation_valid);
  EXPECT_FALSE(c.estimate().measured_x_C);
  EXPECT_EQ(c.counters().rotation_invalid, 1u);
  for (int which = 0; which < 3; ++which) {
    auto g = flow(t0 + static_cast<std::uint64_t>(which + 1) * 40 * kMs, 0.f, 0.f);
    g.rotation.valid = true;
    (which == 0 ? g.rotation.dtheta_x_B_rad : which == 1 ? g.rotation.dtheta_y_B_rad : g.rotation.w_B_rad_s) =
        Vector3d(0.0, NAN, 0.0);
    EXPECT_EQ(c.on_flow(g, t0 + 200 * kMs), ctl::InputStatus::kNonFinite) << which;
  }
  EXPECT_EQ(c.counters().flow.malformed, 3u);
  EXPECT_EQ(c.estimate_count(), 1u);
}

TEST(Controller, ConfigValidationRejectsBadValues) {
  ctl::ControllerConfig cfg;
  cfg.guidance.hover_height_m = 10.0;  // above max_height_ref_m
  EXPECT_THROW(ctl::Controller c(cfg), std::invalid_argument);
  cfg = {};
  cfg.modes.flow_timeout_s = -1.0;
  expect_invalid_naming([&] { cfg.validate(); }, "modes.flow_timeout_s: value -1");
}

// ---- command authority

TEST(Authority, NothingIsObeyedBeforeControlIsTaken) {
  ctl::ControllerConfig cfg;
  ctl::Controller c(cfg);
  ctl::CommandInput cmd;
  cmd.seq = 1;
  cmd.kind = static_cast<int>(CommandKind::kArm);
  cmd.issuer = "gs1";
  EXPECT_EQ(c.on_command(cmd, 1000), ctl::CommandResult::kNotHolder);
  const auto st = c.status(1000);
  EXPECT_TRUE(st.holder.empty());
  EXPECT_EQ(st.last_command_result, ctl::CommandResult::kNotHolder);
  EXPECT_EQ(st.last_command_issuer.view(), "gs1");
  EXPECT_NE(std::string(st.last_command_reason).find("TAKE_CONTROL"), std::string::npos);
  EXPECT_EQ(c.counters().command_not_holder, 1u);
  cmd.seq = 2;
  cmd.kind = static_cast<int>(CommandKind::kTakeControl);
  cmd.issuer = "";
  EXPECT_EQ(c.on_command(cmd, 1000), ctl::CommandResult::kInvalid) << "a holder needs a name";
}

TEST(Authority, ASecondStationCannotMoveOrDisarmTheVehicle) {
  Rig r;
  r.fly();
  ASSERT_EQ(r.reference(Vector3d(0.3, 0, 0), 0.5), ctl::InputStatus::kAccepted);
  r.run(0.1);
  EXPECT_EQ(r.command(CommandKind::kKill, "intruder"), ctl::CommandResult::kNotHolder);
  EXPECT_EQ(r.command(CommandKind::kDisarm, "intruder"), ctl::CommandResult::kNotHolder);
  EXPECT_EQ(r.command(CommandKind::kLand, "intruder"), ctl::CommandResult::kNotHolder);
  EXPECT_EQ(r.reference(Vector3d(-0.5, 0.5, 0), 0.5, "intruder"), ctl::InputStatus::kNotHolder);
  r.run(0.1);
  EXPECT_EQ(r.c->mode(), Mode::kVelocity);
  EXPECT_NEAR(r.c->status(r.now).v_ref_B_m_s.x(), 0.3, 1e-12);
  const auto st = r.c->status(r.now);
  EXPECT_EQ(st.holder.view(), "gs1");
  EXPECT_EQ(st.commands_refused, 3u);
  EXPECT_EQ(st.references_refused, 1u);
  EXPECT_EQ(r.c->counters().reference.refused, 1u);
  EXPECT_EQ(r.c->counters().reference.dropped, 0u) << "a refusal is not a drop";
}

TEST(Authority, TakeOverIsExplicitAndStopsTheOldHoldersReference) {
  Rig r;
  r.fly();
  r.reference(Vector3d(0.3, 0, 0), 0.5);
  r.run(0.1);
  EXPECT_EQ(r.command(CommandKind::kTakeControl, "gs2"), ctl::CommandResult::kAccepted);
  EXPECT_EQ(r.c->status(r.now).holder.view(), "gs2");
  EXPECT_EQ(r.c->counters().takeovers, 2u);  // the rig's own take plus this one
  EXPECT_EQ(r.c->status(r.now).v_ref_B_m_s, Vector3d::Zero()) << "the old holder's reference lapsed";
  EXPECT_EQ(r.reference(Vector3d(0.3, 0, 0)), ctl::InputStatus::kNotHolder);  // gs1 is out
  EXPECT_EQ(r.command(CommandKind::kLand), ctl::CommandResult::kNotHolder);
  // gs2's references need not be newer than gs1's: a take-over restarts the ordering.
  ctl::ReferenceInput ref;
  ref.seq = 1;
  ref.stamp_ns = 5;  // a sender clock far behind gs1's
  ref.v_B_m_s = Vector3d(0, 0.2, 0);
  ref.ttl_s = 0.5;
  ref.issuer = "gs2";
  EXPECT_EQ(r.c->on_reference(ref, r.now), ctl::InputStatus::kAccepted);
  EXPECT_EQ(r.command(CommandKind::kEngage, "gs2"), ctl::CommandResult::kAccepted);
  r.run(0.1);
  EXPECT_NEAR(r.c->status(r.now).v_ref_B_m_s.y(), 0.2, 1e-12);
}

TEST(Authority, AFutureStampedReferenceIsRefusedAndLocksNobodyOut) {
  Rig r;
  r.fly();
  // One hour ahead: refused outright.
  EXPECT_EQ(r.reference(Vector3d(0.5, 0, 0), 0.5, {}, -3600.0), ctl::InputStatus::kFromFuture);
  EXPECT_EQ(r.c->counters().reference.refused, 1u);
  EXPECT_EQ(r.reference(Vector3d(0.1, 0, 0)), ctl::InputStatus::kAccepted) << "the operator is not locked out";
  // Within the tolerance it counts, and holds back older stamps only that long.
  const double ahead_s = r.config.modes.max_future_stamp_s * 0.5;
  EXPECT_EQ(r.reference(Vector3d(0.2, 0, 0), 0.5, {}, -ahead_s), ctl::InputStatus::kAccepted);
  EXPECT_EQ(r.reference(Vector3d(0.1, 0, 0)), ctl::InputStatus::kOutOfOrder);
  r.run(ahead_s + 0.01);
  EXPECT_EQ(r.reference(Vector3d(0.1, 0, 0)), ctl::InputStatus::kAccepted);
}

// ---- ground link, recovery

TEST(LinkLoss, HoversThenLandsAfterTheConfiguredTime) {
  ctl::ControllerConfig cfg;
  cfg.modes.link_loss_land_s = 3.0;
  Rig r(cfg);
  r.fly();
  r.reference(Vector3d(0.2, 0, 0), 0.5);
  r.run(1.0);
  EXPECT_EQ(r.c->mode(), Mode::kHover);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kReferenceStale);
  r.run(1.5);
  EXPECT_EQ(r.c->mode(), Mode::kHover) << "hovers for link_loss_land_s";
  r.run(0.6);
  EXPECT_EQ(r.c->mode(), Mode::kLanding);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kLinkLost);
  EXPECT_EQ(r.c->counters().link_loss_landings, 1u);
  // A link that is alive (even a non-holder's) ... only the holder's counts.
  Rig alive(cfg);
  alive.fly();
  for (int i = 0; i < 50; ++i) {
    alive.reference(Vector3d::Zero(), 0.5);
    alive.run(0.1);
  }
  EXPECT_EQ(alive.c->mode(), Mode::kVelocity);
  Rig other(cfg);
  other.fly();
  for (int i = 0; i < 50; ++i) {
    other.reference(Vector3d::Zero(), 0.5, "intruder");
    other.run(0.1);
  }
  EXPECT_EQ(other.c->mode(), Mode::kLanding);
}

TEST(LinkLoss, ArmedDisarmsOnTheGroundAndLandsInTheAir) {
  ctl::ControllerConfig cfg;
  cfg.modes.link_loss_land_s = 2.0;
  Rig r(cfg);
  r.quality = 0.f;  // on the floor: the cameras are too close to match
  r.height_m = 0.02f;
  r.run(0.5);
  ASSERT_EQ(r.command(CommandKind::kArm), ctl::CommandResult::kAccepted);
  r.run(2.1);
  EXPECT_EQ(r.c->mode(), Mode::kDisarmed);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kLinkLost);
  Rig up(cfg);  // ARM took off: a credible stereo height of 1 m
  up.run(0.5);
  ASSERT_EQ(up.command(CommandKind::kArm), ctl::CommandResult::kAccepted);
  up.run(2.1);
  EXPECT_EQ(up.c->mode(), Mode::kLanding);
  EXPECT_EQ(up.c->reason(), FailsafeReason::kLinkLost);
}

TEST(Recovery, FreshInputsInTheAirLeaveTheFailsafeForHover) {
  Rig r;
  r.fly();
  r.flow_on = false;  // EdgeFlow gone
  for (int i = 0; i < 10; ++i) {
    r.reference(Vector3d::Zero(), 0.5);
    r.run(0.1);
  }
  ASSERT_EQ(r.c->mode(), Mode::kFailsafe);
  EXPECT_EQ(r.c->reason(), FailsafeReason::kFlowStale);
  const double ref_then = r.c->setpoint().height_ref_m;
  EXPECT_LT(ref_then, 1.0);  // descending blind
  r.flow_on = true;  // EdgeFlow back; the vehicle is still at 0.8 m
  r.height_m = 0.8f;
  r.run(0.9);
  EXPECT_EQ(r.c->mode(), Mode::kFailsafe) << "healthy for recovery_healthy_s first";
  r.run(0.3);
  EXPECT_EQ(r.c->mode(), Mode::kHover);
  EXPECT_EQ(r.c->counters().recoveries, 1u);
  EXPECT_NEAR(r.c->setpoint().height_ref_m, 0.8, 1e-6) << "holds the height it is at";

  ctl::ControllerConfig off;
  off.modes.recover_in_air = false;
  Rig latched(off);
  latched.fly();
  latched.flow_on = false;
  latched.run(0.7);
  ASSERT_EQ(latched.c->mode(), Mode::kFailsafe);
  latched.flow_on = true;
  latched.run(2.0);
  EXPECT_EQ(latched.c->mode(), Mode::kFailsafe);
}

TEST(Recovery, NotOnTheGround) {
  Rig r;
  r.fly();
  r.flow_on = false;
  r.run(0.7);
  ASSERT_EQ(r.c->mode(), Mode::kFailsafe);
  r.flow_on = true;
  r.height_m = 0.15f;  // back, but already down there
  r.run(1.5);
  EXPECT_NE(r.c->mode(), Mode::kHover);
}

}  // namespace
