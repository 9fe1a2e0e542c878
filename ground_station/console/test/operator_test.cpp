#include "edgeflight/console/operator.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace edgeflight::console {
namespace {

constexpr std::uint64_t kMs = 1'000'000ull;

struct Fixture : ::testing::Test {
  OperatorConfig cfg;
  Outbox out;
  std::vector<std::string> events;
  void tick(VehicleControl& c, std::uint64_t t) {
    out.clear();
    c.tick(t, out, events);
  }
};

TEST_F(Fixture, StepsByTenthsWithinLimits) {
  VehicleControl c("v", cfg);
  for (int i = 0; i < 3; ++i) c.step(+1, 0);
  EXPECT_DOUBLE_EQ(c.vx_m_s(), 0.3);  // not 0.30000000000000004
  for (int i = 0; i < 10; ++i) c.step(0, -1);
  EXPECT_DOUBLE_EQ(c.vy_m_s(), -0.5);  // clamped to max_vy_m_s
  for (int i = 0; i < 3; ++i) c.step(-1, 0);
  EXPECT_DOUBLE_EQ(c.vx_m_s(), 0.0);
  EXPECT_FALSE(std::signbit(c.vx_m_s()));
  EXPECT_FALSE(c.set_reference(0.9, 0.0));
  EXPECT_DOUBLE_EQ(c.vx_m_s(), 0.5);
  EXPECT_TRUE(c.set_reference(0.25, -0.1));
}

TEST_F(Fixture, NothingIsSentBeforeTheFirstOperatorAction) {
  VehicleControl c("v", cfg);
  tick(c, 1000 * kMs);
  EXPECT_TRUE(out.references.empty());
  EXPECT_TRUE(out.commands.empty());
  EXPECT_FALSE(c.streaming());
}

TEST_F(Fixture, ReferencesGoAtOnceOnChangeThenEveryPeriod) {
  VehicleControl c("v", cfg);
  c.step(0, +1);
  tick(c, 1000 * kMs);
  ASSERT_EQ(out.references.size(), 1u);
  EXPECT_DOUBLE_EQ(out.references[0].vy_m_s, 0.1);
  EXPECT_DOUBLE_EQ(out.references[0].ttl_s, 0.5);
  EXPECT_EQ(out.references[0].vehicle, "v");
  const auto seq1 = out.references[0].seq;
  tick(c, 1050 * kMs);
  EXPECT_TRUE(out.references.empty());  // within the resend period
  tick(c, 1100 * kMs);
  ASSERT_EQ(out.references.size(), 1u);  // re-sent
  EXPECT_GT(out.references[0].seq, seq1);
  c.step(0, +1);
  c.stop();  // space: zero at once, without waiting for the period
  tick(c, 1120 * kMs);
  ASSERT_EQ(out.references.size(), 1u);
  EXPECT_DOUBLE_EQ(out.references[0].vy_m_s, 0.0);
}

TEST_F(Fixture, CommandsAreRetriedWithTheSameSeqUntilAcknowledged) {
  VehicleControl c("v", cfg);  // retry 0.3 s
  c.queue_command(CommandKind::kArm);
  c.queue_command(CommandKind::kEngage);
  tick(c, 1000 * kMs);
  ASSERT_EQ(out.commands.size(), 1u);  // one at a time
  EXPECT_EQ(out.commands[0].kind, CommandKind::kArm);
  EXPECT_EQ(out.commands[0].seq, 1u);
  tick(c, 1200 * kMs);
  EXPECT_TRUE(out.commands.empty());
  tick(c, 1300 * kMs);
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_EQ(out.commands[0].seq, 1u);
  EXPECT_EQ(out.commands[0].attempt, 2);
  c.on_ack(1);
  tick(c, 1310 * kMs);
  ASSERT_EQ(out.commands.size(), 1u);  // the next goes as soon as the first is acknowledged
  EXPECT_EQ(out.commands[0].kind, CommandKind::kEngage);
  EXPECT_EQ(out.commands[0].seq, 2u);
  ASSERT_FALSE(events.empty());
  EXPECT_NE(events[0].find("ARM seq 1 acknowledged"), std::string::npos) << events[0];
  c.on_ack(2);
  tick(c, 1320 * kMs);
  EXPECT_TRUE(out.commands.empty());
  EXPECT_EQ(c.pending_commands(), 0u);
}

TEST_F(Fixture, SeqContinuesAfterTheVehiclesLastAcknowledgement) {
  VehicleControl c("v", cfg);
  c.on_ack(41);  // left over from an earlier console
  c.queue_command(CommandKind::kHover);
  tick(c, 1000 * kMs);
  ASSERT_EQ(out.commands.size(), 1u);
  EXPECT_EQ(out.commands[0].seq, 42u);
}

TEST_F(Fixture, GivesUpAfterTheConfiguredAttempts) {
  cfg.command_attempts = 2;
  VehicleControl c("v", cfg);
  c.queue_command(CommandKind::kLand);
  int sent = 0;
  for (std::uint64_t t = 1000; t < 3000; t += 50) {
    tick(c, t * kMs);
    sent += static_cast<int>(out.commands.size());
  }
  EXPECT_EQ(sent, 2);
  EXPECT_EQ(c.commands_failed(), 1u);
  EXPECT_EQ(c.pending_commands(), 0u);
  ASSERT_FALSE(events.empty());
  EXPECT_NE(events.back().find("not acknowledged after 2 tries"), std::string::npos) << events.back();
}

TEST_F(Fixture, ValidationRejectsTtlShorterThanTheResendPeriod) {
  cfg.ttl_s = 0.05;
  const std::string e = testing::invalid_argument_of([&] { VehicleControl c("v", cfg); });
  EXPECT_NE(e.find("operator.ttl_s"), std::string::npos) << e;
  cfg = OperatorConfig{};
  cfg.step_m_s = 0.0;
  EXPECT_THROW(cfg.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace edgeflight::console
