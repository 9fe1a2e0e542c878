// controller_service as a real process over Fast DDS (domains 50..59): scripted inputs from
// controller_test_inputs (another process), outputs read here. Checks that it arms and engages,
// removes the rotation the gyro reports, commands a tilt toward the reference, hovers when the
// references stop (TTL), fails safe when the flow stops while still publishing set-points, and
// exits 0 on SIGTERM.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "edgeflight/runtime/app.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;

namespace {

template <typename T>
struct Received {
  T sample;
  std::uint64_t rx_ns;  // monotonic, in this process
};

std::uint64_t first_rx(const std::vector<Received<msg::ControllerStatus>>& statuses, msg::FlightMode mode,
                       msg::FailsafeReason reason) {
  for (const auto& s : statuses) {
    if (s.sample.mode() == mode && s.sample.failsafe_reason() == reason) return s.rx_ns;
  }
  return 0;
}

std::string write_temp(const std::string& name, const std::string& text) {
  std::string path = ::testing::TempDir();
  path += name;
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return {};
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path;
}

TEST(ControllerIntegration, ArmEngageHoverOnTtlFailsafeOnFlowLossAndCleanExit) {
  const int dom = ts::unique_domain(50);
  // CI machines are shared: time-outs long enough that scheduling stalls do not trip them.
  const std::string config = write_temp("controller_it.yaml",
                                        "controller:\n  modes:\n    imu_timeout_s: 1.0\n    flow_timeout_s: 1.0\n");
  ASSERT_FALSE(config.empty());
  runtime::CommonOptions common;
  common.domain_id = dom;
  auto opts = runtime::node_options(common, "controller_integration_test");
  opts.heartbeat_period_s = 0;
  runtime::Node node(opts);
  std::vector<Received<msg::ControllerStatus>> statuses;
  std::vector<Received<msg::AttitudeSetpoint>> setpoints;
  std::vector<Received<msg::VelocityEstimate>> velocities;
  msg::Heartbeat last_heartbeat;
  bool have_heartbeat = false;
  node.subscribe<msg::Heartbeat>(std::string(runtime::topic::kHeartbeat), runtime::QosPreset::kState,
                                 [&](const msg::Heartbeat& h, const runtime::SampleMeta&) {
                                   if (h.node() != "controller") return;
                                   last_heartbeat = h;
                                   have_heartbeat = true;
                                 });
  node.subscribe<msg::ControllerStatus>(node.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                        [&](const msg::ControllerStatus& s, const runtime::SampleMeta&) {
                                          statuses.push_back({s, runtime::monotonic_ns()});
                                        });
  node.subscribe<msg::AttitudeSetpoint>(node.topic(runtime::topic::kAttitudeSetpoint), runtime::QosPreset::kCommand,
                                        [&](const msg::AttitudeSetpoint& s, const runtime::SampleMeta&) {
                                          setpoints.push_back({s, runtime::monotonic_ns()});
                                        });
  node.subscribe<msg::VelocityEstimate>(node.topic(runtime::topic::kVelocity), runtime::QosPreset::kSensor,
                                        [&](const msg::VelocityEstimate& s, const runtime::SampleMeta&) {
                                          velocities.push_back({s, runtime::monotonic_ns()});
                                        });

  ts::Process controller({ts::bin("controller_service"), "--domain", std::to_string(dom), "--config", config});
  // Roll oscillating at 1 rad/s amplitude: ~5 px of rotational flow per frame, no translation.
  // ARM at 1 s, ENGAGE at 2.5 s, reference 0.5 m/s right until 5 s (TTL 1 s), flow stops at 8 s.
  ts::Process inputs({ts::bin("controller_test_inputs"), "--domain", std::to_string(dom), "--roll-rate-amp", "1.0",
                      "--roll-rate-hz", "2", "--ref-vy", "0.5", "--ttl", "1.0", "--arm-at", "1.0",
                      "--engage-at", "2.5", "--ref-from", "2.5", "--ref-until", "5.0", "--flow-until", "8.0",
                      "--nan-flow-at", "3.0"});

  const std::uint64_t start = runtime::monotonic_ns();
  std::uint64_t failsafe_seen = 0;
  while (runtime::monotonic_ns() - start < 60'000'000'000ull) {
    node.executor().spin_for(50'000'000);
    if (failsafe_seen == 0) failsafe_seen = first_rx(statuses, msg::MODE_FAILSAFE, msg::FAILSAFE_FLOW_STALE);
    if (failsafe_seen != 0 && runtime::monotonic_ns() - failsafe_seen > 1'500'000'000ull) break;
    if (!controller.running() || !inputs.running()) break;
  }
  controller.signal(SIGTERM);
  const int controller_rc = controller.wait(20);
  inputs.signal(SIGTERM);
  const int inputs_rc = inputs.wait(20);
  EXPECT_EQ(controller_rc, 0) << controller.err();
  EXPECT_EQ(inputs_rc, 0) << inputs.err();
  const std::string log = controller.err() + controller.out();

  const std::uint64_t armed = first_rx(statuses, msg::MODE_ARMED, msg::FAILSAFE_NONE);
  const std::uint64_t velocity = first_rx(statuses, msg::MODE_VELOCITY, msg::FAILSAFE_NONE);
  const std::uint64_t hover = first_rx(statuses, msg::MODE_HOVER, msg::FAILSAFE_REFERENCE_STALE);
  ASSERT_NE(armed, 0u) << log;
  ASSERT_NE(velocity, 0u) << log;
  ASSERT_NE(hover, 0u) << log;
  ASSERT_NE(failsafe_seen, 0u) << log;
  EXPECT_LT(armed, velocity);
  EXPECT_LT(velocity, hover);
  EXPECT_LT(hover, failsafe_seen);
  // TTL: the references stop at 5 s and live 1 s; the flow stops 3 s later (+1 s time-out).
  EXPECT_GT(static_cast<double>(failsafe_seen - hover) * 1e-9, 1.5);
  bool acked_engage = false;
  for (const auto& s : statuses) {
    if (s.sample.mode() == msg::MODE_VELOCITY && s.sample.last_command_seq() == 2) acked_engage = true;
  }
  EXPECT_TRUE(acked_engage) << "ENGAGE (seq 2) not acknowledged";

  // De-rotation: while ARMED (level set-points, no model acceleration) the estimate stays near
  // zero although every frame carries several pixels of rotational flow.
  int armed_estimates = 0;
  for (const auto& v : velocities) {
    if (v.rx_ns <= armed + 200'000'000ull || v.rx_ns >= velocity || !v.sample.valid()) continue;
    ++armed_estimates;
    EXPECT_LT(std::abs(v.sample.v_B_m_s()[1]), 0.05) << "rotation leaked into the velocity";
    EXPECT_LT(std::abs(v.sample.v_raw_B_m_s()[1]), 0.05);
    EXPECT_NE(v.sample.source_stamp_ns(), 0u);
  }
  EXPECT_GT(armed_estimates, 10);  // ~30 frames in the 1.3 s window

  // VELOCITY toward +y (right): roll right (positive) accelerates toward the reference.
  int in_velocity = 0, rolling_right = 0;
  std::set<std::uint64_t> frame_stamps;
  for (const auto& v : velocities) frame_stamps.insert(v.sample.source_stamp_ns());
  int carried = 0;
  for (const auto& sp : setpoints) {
    if (sp.rx_ns > velocity + 200'000'000ull && sp.rx_ns < hover) {
      ++in_velocity;
      EXPECT_TRUE(sp.sample.armed());
      if (sp.sample.roll_rad() > 0.02) ++rolling_right;
      EXPECT_LT(std::abs(sp.sample.pitch_rad()), 0.02);
      if (frame_stamps.count(sp.sample.source_stamp_ns()) != 0) ++carried;
    }
  }
  EXPECT_GT(in_velocity, 50);
  EXPECT_GE(rolling_right, in_velocity * 9 / 10);
  EXPECT_GE(carried, in_velocity * 9 / 10) << "set-points must carry the stamp of a published frame";

  // FAILSAFE with no flow at all: set-points keep coming at the fixed rate, level and descending.
  int after_failsafe = 0;
  double first_h = -1, last_h = -1;
  for (const auto& sp : setpoints) {
    if (sp.rx_ns <= failsafe_seen + 100'000'000ull) continue;
    ++after_failsafe;
    EXPECT_EQ(sp.sample.roll_rad(), 0.0);
    EXPECT_EQ(sp.sample.pitch_rad(), 0.0);
    EXPECT_TRUE(sp.sample.armed());
    if (first_h < 0) first_h = sp.sample.height_ref_m();
    last_h = sp.sample.height_ref_m();
  }
  EXPECT_GT(after_failsafe, 30) << "set-points must not stop with the flow";
  EXPECT_LT(last_h, first_h - 0.1);

  // The NaN and the out-of-order flow result were counted, and nothing non-finite came out.
  ASSERT_TRUE(have_heartbeat);
  // fake_inputs sends exactly one malformed input (the NaN flow); `dropped` also counts what a
  // loaded machine may legitimately drop (an expired reference), so only its lower bound is known.
  EXPECT_EQ(last_heartbeat.malformed(), 1u);
  EXPECT_GE(last_heartbeat.dropped(), 1u);
  EXPECT_GT(last_heartbeat.received(), 1000u);
  for (const auto& sp : setpoints) {
    ASSERT_TRUE(std::isfinite(sp.sample.roll_rad()) && std::isfinite(sp.sample.pitch_rad()) &&
                std::isfinite(sp.sample.height_ref_m()));
  }
  for (const auto& v : velocities) {
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(std::isfinite(v.sample.v_B_m_s()[static_cast<std::size_t>(i)]));
  }
}

TEST(ControllerIntegration, BadConfigKeyFailsAtStartup) {
  const std::string path = write_temp("controller_bad.yaml", "controller:\n  guidance:\n    kp: 2.0\n");
  ASSERT_FALSE(path.empty());
  std::string out, err;
  const int rc = ts::run({ts::bin("controller_service"), "--domain", std::to_string(ts::unique_domain(50)), "--config", path},
                         20, &out, &err);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(err.find("controller.guidance.kp"), std::string::npos) << err;
}

}  // namespace
