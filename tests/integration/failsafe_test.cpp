// Failsafes on the closed loop, every part its own process (hw_bridge sim, edgeflow_service,
// controller_service, a ground_console script) over real DDS (domains 150..159 belong to this
// binary). Each test flies a zero-velocity hover at 1 m, injects one fault and checks on the
// simulator's ground truth that the vehicle never touches the ground faster than 0.5 m/s and is
// never disarmed above 0.05 m; it prints time to failsafe, touchdown speed and recovery time.
//   EdgeFlow killed, restarted 1 s later     -> FAILSAFE (flow stale), back to HOVER in the air
//   EdgeFlow killed for good                 -> blind descent to the ground, never lifts off
//                                               again or disarms in the air
//   hw_bridge stopped (SIGSTOP) for 2 s      -> FAILSAFE (IMU stale), recovery or landing
//   console killed (SIGKILL)                 -> HOVER, LANDING after link_loss_land_s, touchdown
//   console stopped longer than the link time-out -> the same
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <memory>

#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;

namespace {

constexpr double kLinkLossLandS = 3.0;  // shortened for the test (default 10 s)

struct Truth {
  std::uint64_t rx_ns;
  double height_m;       // camera above ground
  bool on_ground;
  double touchdown_speed_m_s;  // the simulator's, at its most recent touchdown
};

struct StatusAt {
  std::uint64_t rx_ns;
  msg::FlightMode mode;
  msg::FailsafeReason reason;
};

double seconds(std::uint64_t a, std::uint64_t b) { return (static_cast<double>(b) - static_cast<double>(a)) * 1e-9; }

class Flight {
 public:
  // `controller_modes`: extra YAML lines under controller.modes for this flight.
  explicit Flight(int domain, const std::string& controller_modes = "") : d_(std::to_string(domain)) {
    runtime::NodeOptions o;
    o.name = "failsafe_observer";
    o.domain_id = domain;
    o.heartbeat_period_s = 0;
    node_ = std::make_unique<runtime::Node>(o);
    node_->subscribe<msg::GroundTruth>(node_->topic(runtime::topic::kGroundTruth), runtime::QosPreset::kSensor,
                                       [this](const msg::GroundTruth& g, const runtime::SampleMeta&) {
      truth.push_back({runtime::monotonic_ns(), g.height_m(), g.on_ground(), g.touchdown_speed_m_s()});
    });
    node_->subscribe<msg::ControllerStatus>(node_->topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                            [this](const msg::ControllerStatus& s, const runtime::SampleMeta&) {
      if (statuses.empty() || statuses.back().mode != s.mode() || statuses.back().reason != s.failsafe_reason()) {
        statuses.push_back({runtime::monotonic_ns(), s.mode(), s.failsafe_reason()});
      }
    });
    const std::string cfg = ts::write_temp_file("failsafe_ctrl_" + d_ + ".yaml",
                                       "controller:\n  modes:\n    link_loss_land_s: " + std::to_string(kLinkLossLandS) + "\n" +
                                           controller_modes);
    sim = std::make_unique<ts::Process>(std::vector<std::string>{ts::bin("hw_bridge"), "sim", "--domain", d_, "--seed", "5"});
    start_flow();
    ctrl = std::make_unique<ts::Process>(
        std::vector<std::string>{ts::bin("controller_service"), "--domain", d_, "--config", cfg});
    spin(2.0);
    const std::string script = ts::write_temp_file("failsafe_script_" + d_ + ".yaml",
                                          "steps:\n  - {t: 0, command: arm}\n  - {t: 3, command: engage}\n"  // ARM takes off from the floor
                                          "  - {t: 3, velocity: [0.0, 0.0]}\n  - {t: 5, command: engage}\n"
                                          "  - {t: 120, velocity: [0.0, 0.0]}\n");
    console = std::make_unique<ts::Process>(
        std::vector<std::string>{ts::bin("ground_console"), "--script", script, "--headless", "--domain", d_});
  }
  ~Flight() {
    for (auto* p : {console.get(), flow.get(), ctrl.get(), sim.get()}) {
      if (p == nullptr || !p->running()) continue;
      p->signal(SIGCONT);
      p->signal(SIGTERM);
      p->wait(20);
    }
  }

  // In flight, EdgeFlow is killed: `t0` when, `fs` when the controller reported FAILSAFE.
  void kill_flow(std::uint64_t& t0, std::uint64_t& fs) {
    ASSERT_NO_FATAL_FAILURE(take_off());
    t0 = runtime::monotonic_ns();
    flow->signal(SIGKILL);
    flow->wait(5);
    ASSERT_TRUE(wait_until([&] { return in(msg::MODE_FAILSAFE); }, 5)) << modes();
    fs = first(msg::MODE_FAILSAFE, t0);
  }
  void start_flow() {
    flow = std::make_unique<ts::Process>(std::vector<std::string>{ts::bin("edgeflow_service"), "--domain", d_});
  }
  void spin(double s) { node_->executor().spin_for(static_cast<std::uint64_t>(s * 1e9)); }
  template <typename Pred>
  bool wait_until(Pred pred, double timeout_s) {
    for (int i = 0; i < static_cast<int>(timeout_s * 20) && !pred(); ++i) spin(0.05);
    return pred();
  }
  bool in(msg::FlightMode m) const { return !statuses.empty() && statuses.back().mode == m; }
  // Flying VELOCITY at about 1 m for a few seconds.
  void take_off() {
    ASSERT_TRUE(wait_until([&] { return in(msg::MODE_VELOCITY); }, 40)) << console->out() << console->err() << ctrl->err();
    spin(3.0);
    ASSERT_TRUE(in(msg::MODE_VELOCITY)) << modes() << ctrl->err();
    ASSERT_GT(truth.back().height_m, 0.8);
  }
  // First status with `mode` received at or after `from` (0: none).
  std::uint64_t first(msg::FlightMode mode, std::uint64_t from) const {
    for (const auto& s : statuses) {
      if (s.rx_ns >= from && s.mode == mode) return s.rx_ns;
    }
    return 0;
  }
  double height_at(std::uint64_t t_ns) const {
    for (const auto& t : truth) {
      if (t.rx_ns >= t_ns) return t.height_m;
    }
    return truth.empty() ? NAN : truth.back().height_m;
  }
  // The simulator's touchdown speed at the first ground contact after `from`; negative when the
  // vehicle never touched the ground.
  double touchdown_speed(std::uint64_t from, std::uint64_t* at = nullptr) const {
    for (const auto& t : truth) {
      if (t.rx_ns < from || !t.on_ground) continue;
      if (at != nullptr) *at = t.rx_ns;
      return t.touchdown_speed_m_s;
    }
    return -1.0;
  }
  // The checks every fault shares: a soft touchdown, no disarm in the air.
  void expect_safe(std::uint64_t from, const char* what) {
    const double v = touchdown_speed(from);
    EXPECT_LT(v, 0.5) << what << ": touchdown too hard";
    for (std::size_t i = 1; i < statuses.size(); ++i) {
      if (statuses[i].rx_ns < from || statuses[i].mode != msg::MODE_DISARMED) continue;
      EXPECT_LE(height_at(statuses[i].rx_ns), 0.05) << what << ": disarmed in the air";
    }
  }
  std::string modes() const {
    std::string s;
    for (const auto& st : statuses) s += std::to_string(st.mode) + "/" + std::to_string(st.reason) + " ";
    return s;
  }

  std::vector<Truth> truth;
  std::vector<StatusAt> statuses;
  std::unique_ptr<ts::Process> sim, flow, ctrl, console;

 private:
  std::string d_;
  std::unique_ptr<runtime::Node> node_;
};

TEST(Failsafe, EdgeflowKilledAndRestartedRecoversInTheAir) {
  // How long a restarted edgeflow_service takes to publish again depends on the machine's load
  // (1.2 s here idle, over 2.5 s with a sanitizer run beside it); at the default 0.3 m/s blind
  // descent from 1 m the vehicle is below land_disarm_height_m after 2.5 s and lands. The
  // property under test is the recovery, so the descent is slowed to leave a wide window.
  Flight f(ts::unique_domain(150), "    failsafe_descent_rate_m_s: 0.1\n");
  std::uint64_t t0 = 0, fs = 0;
  ASSERT_NO_FATAL_FAILURE(f.kill_flow(t0, fs));
  f.spin(1.0);
  const std::uint64_t restart = runtime::monotonic_ns();
  f.start_flow();
  ASSERT_TRUE(f.wait_until([&] { return f.in(msg::MODE_HOVER); }, 20)) << f.modes() << f.ctrl->err();
  const std::uint64_t rec = f.first(msg::MODE_HOVER, restart);
  f.spin(3.0);
  EXPECT_TRUE(f.in(msg::MODE_HOVER)) << f.modes();
  EXPECT_LT(f.touchdown_speed(t0), 0.0) << "touched the ground";
  f.expect_safe(t0, "edgeflow restart");
  double low = INFINITY;
  for (const auto& t : f.truth) {
    if (t.rx_ns >= t0) low = std::min(low, t.height_m);
  }
  std::printf("edgeflow killed: FAILSAFE after %.3f s; restarted 1 s later: HOVER %.2f s after the restart, "
              "lowest true height %.2f m, no touchdown\n",
              seconds(t0, fs), seconds(restart, rec), low);
}

TEST(Failsafe, EdgeflowGoneDescendsBlindAndNeverLiftsOffOrDisarmsInTheAir) {
  Flight f(ts::unique_domain(150));
  std::uint64_t t0 = 0, fs = 0;
  ASSERT_NO_FATAL_FAILURE(f.kill_flow(t0, fs));
  std::uint64_t contact = 0;
  ASSERT_TRUE(f.wait_until([&] { return f.touchdown_speed(t0, &contact) >= 0.0; }, 15)) << "never reached the ground";
  f.spin(2.0);
  EXPECT_TRUE(f.in(msg::MODE_FAILSAFE)) << "blind: no touchdown can be confirmed, " << f.modes();
  // EdgeFlow back on the floor: no credible stereo height above the ground, so no recovery
  // lifts it off again; a touchdown may or may not be confirmed (that needs a low stereo height).
  const std::uint64_t back = runtime::monotonic_ns();
  f.start_flow();
  f.spin(10.0);
  EXPECT_EQ(f.first(msg::MODE_HOVER, back), 0u) << "lifted off from the floor: " << f.modes();
  double highest = 0;
  for (const auto& t : f.truth) {
    if (t.rx_ns >= contact) highest = std::max(highest, t.height_m);
  }
  EXPECT_LE(highest, 0.05) << "left the floor after touchdown";
  f.expect_safe(t0, "edgeflow gone");
  const std::uint64_t disarmed = f.first(msg::MODE_DISARMED, t0);
  std::printf("edgeflow killed for good: FAILSAFE after %.3f s, touchdown %.2f s later at %.3f m/s, stays on the "
              "floor (highest %.3f m) once EdgeFlow returns; %s\n",
              seconds(t0, fs), seconds(fs, contact), f.touchdown_speed(t0), highest,
              disarmed != 0 ? ("DISARMED at a true height of " + std::to_string(f.height_at(disarmed)) + " m").c_str()
                            : "still armed at height reference 0 (DISARM from the holder is accepted)");
}

TEST(Failsafe, HwBridgeStoppedForTwoSeconds) {
  Flight f(ts::unique_domain(150));
  ASSERT_NO_FATAL_FAILURE(f.take_off());
  const std::uint64_t t0 = runtime::monotonic_ns();
  f.sim->signal(SIGSTOP);
  f.spin(2.0);
  f.sim->signal(SIGCONT);
  const std::uint64_t resumed = runtime::monotonic_ns();
  const std::uint64_t fs = f.first(msg::MODE_FAILSAFE, t0);
  ASSERT_NE(fs, 0u) << f.modes();
  f.spin(8.0);
  const std::uint64_t rec = f.first(msg::MODE_HOVER, resumed);
  f.expect_safe(t0, "hw_bridge stopped");
  const double v = f.touchdown_speed(t0);
  std::printf("hw_bridge stopped 2 s: FAILSAFE after %.3f s; %s; touchdown %s\n", seconds(t0, fs),
              rec != 0 ? ("HOVER " + std::to_string(seconds(resumed, rec)) + " s after it resumed").c_str()
                       : "no recovery",
              v < 0 ? "none" : (std::to_string(v) + " m/s").c_str());
  std::size_t truths_after = 0;
  for (const auto& t : f.truth) truths_after += t.rx_ns >= resumed ? 1 : 0;
  EXPECT_NE(rec, 0u) << "no recovery in the air: " << f.modes() << "; " << truths_after
                     << " ground truths after the resume, hw_bridge " << (f.sim->running() ? "running" : "gone")
                     << "\n--- hw_bridge:\n" << f.sim->err() << "\n--- edgeflow_service:\n" << f.flow->err()
                     << "\n--- controller_service:\n" << f.ctrl->err();
}

void link_loss(Flight& f, bool kill, const char* what) {
  ASSERT_NO_FATAL_FAILURE(f.take_off());
  const std::uint64_t t0 = runtime::monotonic_ns();
  f.console->signal(kill ? SIGKILL : SIGSTOP);
  ASSERT_TRUE(f.wait_until([&] { return f.in(msg::MODE_HOVER); }, 3)) << f.modes();
  const std::uint64_t hover = f.first(msg::MODE_HOVER, t0);
  ASSERT_TRUE(f.wait_until([&] { return f.in(msg::MODE_LANDING); }, kLinkLossLandS + 3)) << f.modes();
  const std::uint64_t landing = f.first(msg::MODE_LANDING, t0);
  if (!kill) {
    f.spin(1.0);
    f.console->signal(SIGCONT);  // the link is back: the landing goes on (only the holder may stop it)
  }
  ASSERT_TRUE(f.wait_until([&] { return f.in(msg::MODE_DISARMED); }, 20)) << f.modes();
  const std::uint64_t disarmed = f.first(msg::MODE_DISARMED, t0);
  std::uint64_t contact = 0;
  const double v = f.touchdown_speed(t0, &contact);
  EXPECT_GE(v, 0.0) << "disarmed without touching the ground";
  f.expect_safe(t0, what);
  std::printf("%s: HOVER after %.2f s, LANDING after %.2f s (link_loss_land_s %.1f), touchdown at %.3f m/s, "
              "DISARMED %.2f s after touchdown at a true height of %.3f m\n",
              what, seconds(t0, hover), seconds(t0, landing), kLinkLossLandS, v, seconds(contact, disarmed),
              f.height_at(disarmed));
}

TEST(Failsafe, ConsoleKilledHoversThenLands) {
  Flight f(ts::unique_domain(150));
  link_loss(f, true, "console killed");
}

TEST(Failsafe, LinkCutLongerThanTheTimeOutLands) {
  Flight f(ts::unique_domain(150));
  link_loss(f, false, "console stopped (link cut)");
}

}  // namespace
