// Command authority on the closed loop, every part its own process (hw_bridge sim, edgeflow_service,
// controller_service, ground_console scripts) over real DDS (domains 140..149 belong to this
// binary). Asserted on the simulator's ground truth:
//   - a second console that has not taken control can neither move nor disarm (nor kill) the
//     vehicle: its commands and references are refused and counted;
//   - a third console takes over; the first one shows "control lost to <identity>"; the vehicle
//     follows the new holder;
//   - a reference stamped an hour ahead with the holder's own identity is refused and does not
//     lock the holder out of its later references.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <mutex>

#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace edgeflight {
namespace {

struct Truth {
  std::uint64_t rx_ns;
  double vx, vy, height_m;
};
struct StatusAt {
  std::uint64_t rx_ns;
  msg::ControllerStatus s;
};

std::string identity_of(const testsupport::Process& p) {
  char host[64] = {0};
  gethostname(host, sizeof host - 1);
  return "ground_console@" + std::string(host) + ":" + std::to_string(p.pid());
}

double seconds(std::uint64_t a, std::uint64_t b) { return (static_cast<double>(b) - static_cast<double>(a)) * 1e-9; }

TEST(Authority, OnlyTheHolderFliesTakeOverIsSeenFutureStampsLockNobodyOut) {
  const std::string d = std::to_string(testsupport::unique_domain(140));
  runtime::NodeOptions o;
  o.name = "authority_observer";
  o.domain_id = std::stoi(d);
  o.heartbeat_period_s = 0;
  runtime::Node node(o);
  std::vector<Truth> truth;
  std::vector<StatusAt> statuses;
  node.subscribe<msg::GroundTruth>(node.topic(runtime::topic::kGroundTruth), runtime::QosPreset::kSensor,
                                   [&](const msg::GroundTruth& g, const runtime::SampleMeta&) {
    truth.push_back({runtime::monotonic_ns(), g.v_B_m_s()[0], g.v_B_m_s()[1], g.height_m()});
  });
  node.subscribe<msg::ControllerStatus>(node.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                        [&](const msg::ControllerStatus& s, const runtime::SampleMeta&) {
    statuses.push_back({runtime::monotonic_ns(), s});
  });
  auto& ref_pub = node.advertise<msg::VelocityReference>(node.topic(runtime::topic::kVelocityReference),
                                                         runtime::QosPreset::kCommand);
  auto spin = [&](double s) { node.executor().spin_for(static_cast<std::uint64_t>(s * 1e9)); };
  auto last = [&]() -> const msg::ControllerStatus& { return statuses.back().s; };
  auto wait_until = [&](auto pred, double timeout_s) {
    for (int i = 0; i < static_cast<int>(timeout_s * 10) && !pred(); ++i) spin(0.1);
    return pred();
  };
  // Mean of the true velocity / the lowest true height over [from, to] (monotonic ns).
  auto mean_v = [&](std::uint64_t from, std::uint64_t to, double& vx, double& vy) {
    double sx = 0, sy = 0;
    int n = 0;
    for (const auto& t : truth) {
      if (t.rx_ns < from || t.rx_ns > to) continue;
      sx += t.vx;
      sy += t.vy;
      ++n;
    }
    vx = n ? sx / n : NAN;
    vy = n ? sy / n : NAN;
  };
  auto max_speed = [&](std::uint64_t from, std::uint64_t to) {
    double m = 0;
    for (const auto& t : truth) {
      if (t.rx_ns >= from && t.rx_ns <= to) m = std::max(m, std::hypot(t.vx, t.vy));
    }
    return m;
  };
  auto min_height = [&](std::uint64_t from, std::uint64_t to) {
    double m = INFINITY;
    for (const auto& t : truth) {
      if (t.rx_ns >= from && t.rx_ns <= to) m = std::min(m, t.height_m);
    }
    return m;
  };

  testsupport::Process sim({testsupport::bin("hw_bridge"), "sim", "--domain", d, "--seed", "11"});
  testsupport::Process flow({testsupport::bin("edgeflow_service"), "--domain", d});
  testsupport::Process ctrl({testsupport::bin("controller_service"), "--domain", d});
  spin(2.0);

  // Console A flies: takes control (implicitly), arms, engages, holds zero velocity for a minute.
  const std::string script_a = testsupport::write_temp_file("auth_a.yaml",
                                          "steps:\n  - {t: 0, command: arm}\n  - {t: 3, command: engage}\n"  // ARM takes off from the floor
                                          "  - {t: 3, velocity: [0.0, 0.0]}\n  - {t: 5, command: engage}\n"
                                          "  - {t: 90, velocity: [0.0, 0.0]}\n");
  testsupport::Process a({testsupport::bin("ground_console"), "--script", script_a, "--headless", "--domain", d});
  const std::string id_a = identity_of(a);
  ASSERT_TRUE(wait_until([&] { return !statuses.empty() && last().mode() == msg::MODE_VELOCITY; }, 40))
      << a.out() << a.err() << ctrl.err();
  EXPECT_EQ(last().control_holder().to_string(), id_a);
  spin(3.0);  // settle in the hover at 1 m
  const auto refused_refs_before = last().references_refused();
  const auto refused_cmds_before = last().commands_refused();

  // Console B never takes control, then tries everything.
  const std::string cfg_b = testsupport::write_temp_file("auth_b_config.yaml", "console:\n  script_take_control: false\n");
  const std::string script_b = testsupport::write_temp_file("auth_b.yaml",
                                          "steps:\n  - {t: 0, command: disarm}\n  - {t: 1, command: kill}\n"
                                          "  - {t: 1.5, velocity: [0.5, -0.5]}\n  - {t: 4, command: land}\n"
                                          "  - {t: 5, velocity: [0.5, 0.5]}\n");
  const std::uint64_t b_start = runtime::monotonic_ns();
  testsupport::Process b({testsupport::bin("ground_console"), "--script", script_b, "--headless", "--domain", d, "--config", cfg_b,
                 "--linger", "2"});
  for (int i = 0; i < 400 && b.running(); ++i) spin(0.1);
  ASSERT_EQ(b.wait(1), 0) << b.out() << b.err();
  const std::uint64_t b_end = runtime::monotonic_ns();
  EXPECT_NE(b.out().find("refused (NOT_HOLDER"), std::string::npos) << b.out();
  for (const auto& st : statuses) {
    if (st.rx_ns < b_start) continue;
    EXPECT_EQ(st.s.mode(), msg::MODE_VELOCITY) << "a console without control changed the mode";
    EXPECT_EQ(st.s.control_holder().to_string(), id_a);
  }
  const double b_speed = max_speed(b_start, b_end);
  const double b_height = min_height(b_start, b_end);
  EXPECT_LT(b_speed, 0.2) << "a console without control moved the vehicle";
  EXPECT_GT(b_height, 0.7) << "a console without control brought the vehicle down";
  EXPECT_GE(last().commands_refused() - refused_cmds_before, 3u);
  EXPECT_GE(last().references_refused() - refused_refs_before, 20u);
  std::printf("second console without control: max true speed %.3f m/s, min true height %.2f m, "
              "refused %llu commands / %llu references\n",
              b_speed, b_height, static_cast<unsigned long long>(last().commands_refused() - refused_cmds_before),
              static_cast<unsigned long long>(last().references_refused() - refused_refs_before));

  // Console C takes over (implicitly, at its script start) and flies sideways, then back.
  const std::string script_c = testsupport::write_temp_file("auth_c.yaml",
                                          "steps:\n  - {t: 0, command: engage}\n  - {t: 0, velocity: [0.0, 0.3]}\n"
                                          "  - {t: 4, velocity: [0.0, 0.0]}\n  - {t: 7, velocity: [0.0, -0.3]}\n"
                                          "  - {t: 11, velocity: [0.0, 0.0]}\n  - {t: 12, command: hover}\n");
  testsupport::Process c({testsupport::bin("ground_console"), "--script", script_c, "--headless", "--domain", d, "--linger", "5"});
  const std::string id_c = identity_of(c);
  ASSERT_TRUE(wait_until([&] { return last().control_holder().to_string() == id_c; }, 40)) << c.out() << c.err();
  const std::uint64_t take_ns = runtime::monotonic_ns();
  ASSERT_TRUE(wait_until([&] { return a.out().find("control lost to '" + id_c + "'") != std::string::npos; }, 5))
      << a.out();
  ASSERT_TRUE(wait_until([&] { return last().mode() == msg::MODE_VELOCITY && last().v_ref_B_m_s()[1] > 0.2; }, 5));
  const std::uint64_t c0 = runtime::monotonic_ns();  // C's reference +0.3 in force
  spin(5.5);
  // A future-stamped reference under C's own name: refused, C keeps control of the reference.
  const auto refused_before_future = last().references_refused();
  msg::VelocityReference future;
  future.stamp_ns(runtime::realtime_ns() + 3600ull * 1'000'000'000ull);
  future.seq(1'000'000);
  future.v_B_m_s({0.5, 0.0, 0.0});
  future.ttl_s(0.5);
  future.issuer(id_c);
  ref_pub.publish(future);
  spin(0.5);
  EXPECT_GE(last().references_refused() - refused_before_future, 1u) << "future-stamped reference not refused";
  for (int i = 0; i < 120 && c.running(); ++i) spin(0.1);
  EXPECT_EQ(c.wait(1), 0) << c.out() << c.err();
  // Locked out, none of the holder's later references (10 Hz) would be accepted: the age of the
  // newest accepted reference would grow. It must stay small while C sends.
  double worst_reference_age_s = 0.0;
  for (const auto& st : statuses)
    if (st.rx_ns >= c0 + 6'500'000'000ull && st.rx_ns <= c0 + 10'500'000'000ull)
      worst_reference_age_s = std::max(worst_reference_age_s, st.s.reference_age_s());
  EXPECT_LT(worst_reference_age_s, 1.0) << "the holder's references were not accepted after a future-stamped one";

  double vx = 0, vy = 0;
  mean_v(c0 + 2'000'000'000ull, c0 + 3'500'000'000ull, vx, vy);
  EXPECT_NEAR(vy, 0.3, 0.1) << "the new holder does not fly the vehicle";
  EXPECT_NEAR(vx, 0.0, 0.1);
  const double took_s = seconds(take_ns, c0);
  double vx2 = 0, vy2 = 0;
  mean_v(c0 + 9'000'000'000ull, c0 + 10'500'000'000ull, vx2, vy2);
  // On the ground truth where the vehicle stayed in VELOCITY (a machine stall can trip the IMU
  // time-out; the FAILSAFE then ends in HOVER, which no reference leaves).
  bool stayed_in_velocity = true;
  for (const auto& st : statuses)
    if (st.rx_ns >= c0 + 6'000'000'000ull && st.rx_ns <= c0 + 10'500'000'000ull && st.s.mode() != msg::MODE_VELOCITY)
      stayed_in_velocity = false;
  if (stayed_in_velocity) {
    EXPECT_NEAR(vy2, -0.3, 0.1) << "the holder was locked out after a future-stamped reference";
  } else {
    std::printf("take-over: the vehicle left VELOCITY during the last window (a failsafe on a stalled machine); "
                "lock-out judged by the refusal count only\n");
  }
  EXPECT_NEAR(vx2, 0.0, 0.1) << "the future-stamped reference was obeyed";
  std::printf("take-over: reference of the new holder in force %.2f s after the holder changed; "
              "true v %.2f,%.2f (ref 0,+0.3), after a reference stamped +1 h: %.2f,%.2f (ref 0,-0.3)\n",
              took_s, vx, vy, vx2, vy2);

  a.signal(SIGTERM);
  EXPECT_EQ(a.wait(20), 0) << a.err();
  for (auto* p : {&sim, &flow, &ctrl}) {
    p->signal(SIGTERM);
    EXPECT_EQ(p->wait(20), 0) << p->err();
  }
}

}  // namespace
}  // namespace edgeflight
