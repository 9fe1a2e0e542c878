// IDL <-> core conversions of the console's DDS adapter (no participant needed).
#include "edgeflight/console_node/console_node.hpp"

#include <gtest/gtest.h>

namespace edgeflight::console {
namespace {

TEST(ConsoleNodeConversion, ControllerStatus) {
  msg::ControllerStatus m;
  m.seq(7);
  m.mode(msg::MODE_FAILSAFE);
  m.failsafe_reason(msg::FAILSAFE_REFERENCE_STALE);
  m.flow_age_s(0.1);
  m.imu_age_s(0.2);
  m.reference_age_s(0.6);
  m.last_command_seq(12);
  m.last_command_issuer("gs@h:1");
  m.last_command_result(msg::RESULT_NOT_HOLDER);
  m.last_command_reason("another ground station holds control");
  m.control_holder("gs@h:2");
  m.commands_refused(3);
  m.references_refused(40);
  m.v_ref_B_m_s({0.1, -0.3, 0.0});
  const StatusSample s = from_msg(m);
  EXPECT_EQ(s.seq, 7u);
  EXPECT_EQ(s.mode, FlightMode::kFailsafe);
  EXPECT_EQ(s.failsafe, FailsafeReason::kReferenceStale);
  EXPECT_DOUBLE_EQ(s.reference_age_s, 0.6);
  EXPECT_EQ(s.last_command_seq, 12u);
  EXPECT_EQ(s.last_command_issuer, "gs@h:1");
  EXPECT_EQ(s.last_command_result, CommandResult::kNotHolder);
  EXPECT_EQ(s.last_command_reason, "another ground station holds control");
  EXPECT_EQ(s.control_holder, "gs@h:2");
  EXPECT_EQ(s.commands_refused, 3u);
  EXPECT_EQ(s.references_refused, 40u);
  EXPECT_DOUBLE_EQ(s.v_ref_B_m_s[1], -0.3);
  // Every IDL mode has a name of its own.
  for (auto mode : {msg::MODE_DISARMED, msg::MODE_ARMED, msg::MODE_VELOCITY, msg::MODE_HOVER, msg::MODE_LANDING,
                    msg::MODE_FAILSAFE}) {
    m.mode(mode);
    EXPECT_NE(from_msg(m).mode, FlightMode::kUnknown);
  }
}

TEST(ConsoleNodeConversion, HeartbeatVelocityFlowTruth) {
  msg::Heartbeat hb;
  hb.vehicle("pocket2");
  hb.node("controller_service");
  hb.host("drone");
  hb.pid(99);
  hb.state(msg::NODE_DEGRADED);
  hb.dropped(3);
  const HeartbeatSample h = from_msg(hb);
  EXPECT_EQ(h.vehicle, "pocket2");
  EXPECT_EQ(h.node, "controller_service");
  EXPECT_EQ(h.state, NodeState::kDegraded);
  EXPECT_EQ(h.dropped, 3u);

  msg::VelocityEstimate v;
  v.v_B_m_s({0.2, 0.1, 0.0});
  v.height_m(1.5);
  v.quality(0.7f);
  v.valid(true);
  const VelocitySample vs = from_msg(v);
  EXPECT_DOUBLE_EQ(vs.v_B_m_s[0], 0.2);
  EXPECT_DOUBLE_EQ(vs.height_m, 1.5);
  EXPECT_TRUE(vs.valid);

  msg::EdgeFlowResult f;
  f.height_m(0.9f);
  f.height_valid(true);
  f.quality_x(0.5f);
  f.horizon_y(4);
  const FlowSample fs = from_msg(f);
  EXPECT_FLOAT_EQ(fs.height_m, 0.9f);
  EXPECT_EQ(fs.horizon_y, 4);

  msg::GroundTruth g;
  g.v_B_m_s({-0.1, 0.0, 0.0});
  g.velocity_valid(false);
  EXPECT_FALSE(from_msg(g).velocity_valid);
}

TEST(ConsoleNodeConversion, CommandKinds) {
  EXPECT_EQ(to_msg(CommandKind::kArm), msg::CMD_ARM);
  EXPECT_EQ(to_msg(CommandKind::kDisarm), msg::CMD_DISARM);
  EXPECT_EQ(to_msg(CommandKind::kEngage), msg::CMD_ENGAGE);
  EXPECT_EQ(to_msg(CommandKind::kHover), msg::CMD_HOVER);
  EXPECT_EQ(to_msg(CommandKind::kLand), msg::CMD_LAND);
  EXPECT_EQ(to_msg(CommandKind::kTakeControl), msg::CMD_TAKE_CONTROL);
  EXPECT_EQ(to_msg(CommandKind::kKill), msg::CMD_KILL);
}

}  // namespace
}  // namespace edgeflight::console
