// Four vehicles on one ground station, every part its own process over real DDS (domains
// 220..225 belong to this binary): deploy/stacks/swarm.yaml started by `efctl launch`, its ground
// station a headless console script flying pocket3 (`--set script=... --set vehicle=pocket3`).
// Asserted:
//   - the console lists all four vehicles (its headless lines, link OK);
//   - pocket3 follows the reference (its true velocity), the other three get no reference and no
//     command (their controllers refuse none and hold none) and do not move;
//   - every simulator publishes 25 Hz frames and 500 Hz IMU (sequence numbers over stamps) and
//     keeps its clock to the wall clock: no simulator reports a late tick;
//   - run as an operator runs it (the console on the launcher's terminal, under tmux), the console
//     lists all four, Tab selects pocket3 and taking control reaches pocket3 alone.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include "edgeflight/sim/config.hpp"
#include "edgeflight/testsupport/process.hpp"
#include "swarm_probe.hpp"

namespace edgeflight {
namespace {

namespace ts = testsupport;

const std::vector<std::string> kVehicles = {"pocket1", "pocket2", "pocket3", "pocket4"};

// Mean true velocity of a vehicle over [from, to] (monotonic ns).
void mean_velocity(const swarm::VehicleProbe& v, std::uint64_t from, std::uint64_t to, double& vx, double& vy) {
  double sx = 0, sy = 0;
  int n = 0;
  for (const auto& t : v.truth) {
    if (t.rx_ns < from || t.rx_ns > to) continue;
    sx += t.v_B_m_s[0];
    sy += t.v_B_m_s[1];
    ++n;
  }
  vx = n > 0 ? sx / n : NAN;
  vy = n > 0 ? sy / n : NAN;
}

// The launcher's run directory of a test, removed however the test ends.
struct RunDir {
  std::string path;
  explicit RunDir(const std::string& tag)
      : path((std::filesystem::temp_directory_path() / ("ef_" + tag + "_" + std::to_string(getpid()))).string()) {}
  ~RunDir() { std::filesystem::remove_all(path); }
};

double max_speed(const swarm::VehicleProbe& v, std::uint64_t from) {
  double m = 0;
  for (const auto& t : v.truth) {
    if (t.rx_ns >= from) m = std::max(m, std::hypot(t.v_B_m_s[0], t.v_B_m_s[1]));
  }
  return m;
}

double max_distance_xy(const swarm::VehicleProbe& v, std::uint64_t from) {
  const swarm::TruthPoint* start = nullptr;
  double m = 0;
  for (const auto& t : v.truth) {
    if (t.rx_ns < from) continue;
    if (start == nullptr) start = &t;
    m = std::max(m, std::hypot(t.p_W_m[0] - start->p_W_m[0], t.p_W_m[1] - start->p_W_m[1]));
  }
  return m;
}

TEST(Swarm, AReferenceToPocket3MovesOnlyPocket3AndEverySimulatorStaysRealTime) {
  const int domain = ts::unique_domain(220);
  swarm::SwarmProbe probe(domain, kVehicles);

  // Arm (take-off to the hover height), engage, 0.3 m/s forward for 6 s, stop, hover.
  const std::string script = ts::write_temp_file("swarm_pocket3.yaml",
                                                 "steps:\n  - {t: 0, command: arm}\n  - {t: 3, command: engage}\n"
                                                 "  - {t: 3, velocity: [0.0, 0.0]}\n  - {t: 6, velocity: [0.3, 0.0]}\n"
                                                 "  - {t: 12, velocity: [0.0, 0.0]}\n  - {t: 14, command: hover}\n");
  // The launcher's run directory (logs, the resolved stack): the test's own, removed at the end.
  const RunDir run_dir_guard("swarm_test");
  const std::string& run_dir = run_dir_guard.path;
  ts::Process stack({ts::bin("efctl"), "launch", ts::source_path("deploy/stacks/swarm.yaml"), "--set",
                     "domain=" + std::to_string(domain), "--set", "script=" + script,
                     "--set", "vehicle=pocket3", "--set", "out=" + run_dir});
  auto wait_until = [&](auto pred, double timeout_s) {
    for (int i = 0; i < static_cast<int>(timeout_s * 10) && !pred(); ++i) probe.spin(0.1);
    return pred();
  };
  auto all = [&](auto pred) {
    for (const auto& n : kVehicles) {
      if (!pred(probe.vehicle(n))) return false;
    }
    return true;
  };
  ASSERT_TRUE(wait_until([&] { return all([](const swarm::VehicleProbe& v) { return v.has_status && v.has_sim_heartbeat; }); }, 60))
      << stack.out() << stack.err();

  // The script's flight: pocket3 in VELOCITY with the forward reference in force.
  swarm::VehicleProbe& p3 = probe.vehicle("pocket3");
  ASSERT_TRUE(wait_until([&] { return p3.status.mode() == msg::MODE_VELOCITY; }, 60)) << stack.out() << stack.err();
  const std::uint64_t engaged_ns = runtime::monotonic_ns();
  probe.start_window();
  const double machine0_s = swarm::machine_busy_seconds();
  double swarm0_s = 0;  // CPU of the stack's processes (the launcher's children)
  for (pid_t c : swarm::children_of(stack.pid())) swarm0_s += std::max(0.0, swarm::cpu_seconds(c));
  std::map<std::string, long> late_before;  // start-up included: told apart in the message
  std::map<std::string, std::uint64_t> dropped_before;
  for (const auto& n : kVehicles) {
    late_before[n] = swarm::late_ticks_of(probe.vehicle(n).sim_detail);
    dropped_before[n] = probe.vehicle(n).sim_dropped;
  }
  ASSERT_TRUE(wait_until([&] { return p3.status.v_ref_B_m_s()[0] > 0.25; }, 10)) << stack.out();
  const std::uint64_t ref_ns = runtime::monotonic_ns();
  probe.spin(5.5);
  const std::uint64_t ref_end_ns = runtime::monotonic_ns();
  probe.spin(1.0);
  const double window_s = probe.window_s();
  double swarm1_s = 0;
  for (pid_t c : swarm::children_of(stack.pid())) swarm1_s += std::max(0.0, swarm::cpu_seconds(c));
  // When a simulator runs late, this says whose load it was: the swarm's or the rest of the machine's.
  std::printf("window %.1f s: the swarm's processes used %.0f %% of one core, the whole machine %.0f %%; load average %s\n",
              window_s, 100.0 * (swarm1_s - swarm0_s) / window_s,
              100.0 * (swarm::machine_busy_seconds() - machine0_s) / window_s, swarm::load_average().c_str());

  double vx = 0, vy = 0;
  mean_velocity(p3, ref_ns + 2'500'000'000ull, ref_end_ns, vx, vy);
  EXPECT_NEAR(vx, 0.3, 0.1) << "pocket3 does not follow its reference";
  EXPECT_NEAR(vy, 0.0, 0.1);
  std::printf("pocket3: true v %+.2f,%+.2f m/s (reference +0.30,+0.00)\n", vx, vy);

  for (const auto& n : kVehicles) {
    swarm::VehicleProbe& v = probe.vehicle(n);
    const long late = swarm::late_ticks_of(v.sim_detail);
    std::printf("%s: frames %.2f Hz published / %.2f Hz here, IMU %.1f / %.1f Hz over %.1f s, late ticks %ld "
                "(%ld before the window), max speed %.3f m/s, moved %.3f m\n",
                n.c_str(), probe.frame_published_hz(n), probe.frame_rate_hz(n), probe.imu_published_hz(n),
                probe.imu_rate_hz(n), window_s, late, late_before[n], max_speed(v, engaged_ns),
                max_distance_xy(v, engaged_ns));
    // Published at the rates on the simulator's clock, and that clock kept to the wall clock (no
    // late tick). What arrives here is printed only: it measures this observer, a normal-priority
    // process that a loaded machine starves first, not the swarm.
    // The camera model drops frames (camera.frame_drop_rate): over ~240 slots their count is
    // Poisson with a mean of ~1.4, so up to ~8 may go (1 Hz); a rate off by more is the clock.
    const edgeflight::sim::CameraConfig cam;
    EXPECT_NEAR(probe.frame_published_hz(n), cam.rate_hz * (1.0 - cam.frame_drop_rate), 1.0) << n;
    EXPECT_NEAR(probe.imu_published_hz(n), 500.0, 5.0) << n;
    EXPECT_GT(probe.frame_rate_hz(n), 0.0) << n;
    // While the swarm flies: a late tick while thirteen processes start at once on two cores (DDS
    // discovery of all of them) is printed above, not counted here.
    EXPECT_EQ(late - late_before[n], 0) << n << ": " << v.sim_detail;
    EXPECT_EQ(v.sim_dropped - dropped_before[n], 0u) << n << ": " << v.sim_detail;
    if (n == "pocket3") continue;
    // Never addressed: no reference accepted or refused, no command, nobody in control.
    EXPECT_EQ(v.status.mode(), msg::MODE_DISARMED) << n;
    EXPECT_EQ(v.status.references_refused(), 0u) << n << ": got references meant for pocket3";
    EXPECT_EQ(v.status.commands_refused(), 0u) << n << ": got commands meant for pocket3";
    EXPECT_LT(v.status.reference_age_s(), 0.0) << n << ": accepted a reference (-1: never)";
    EXPECT_EQ(v.status.last_command_seq(), 0u) << n << ": handled a command";
    EXPECT_EQ(v.status.control_holder().to_string(), "") << n;
    EXPECT_LT(max_speed(v, engaged_ns), 0.05) << n;
    EXPECT_LT(max_distance_xy(v, engaged_ns), 0.05) << n;
  }

  // The scripted console ends the stack (hover, then its linger): every vehicle was in its lines.
  for (int i = 0; i < 300 && stack.running(); ++i) probe.spin(0.1);
  EXPECT_EQ(stack.wait(30), 0) << stack.out() << stack.err();
  const std::string out = stack.out();
  for (const auto& n : kVehicles) {
    bool listed_ok = false;  // a headless line "t=.. <vehicle> mode=.. link=OK .."
    for (std::size_t at = out.find(" " + n + " mode="); at != std::string::npos && !listed_ok;
         at = out.find(" " + n + " mode=", at + 1)) {
      const std::string line = out.substr(at, out.find('\n', at) - at);
      listed_ok = line.find(" link=OK ") != std::string::npos;
    }
    EXPECT_TRUE(listed_ok) << n << " not listed by the console with link OK:\n" << out;
    if (n != "pocket3") {
      EXPECT_NE(out.find(n + " mode=DISARMED failsafe=NONE"), std::string::npos) << out;
    }
  }
  EXPECT_NE(out.find("pocket3 mode=VELOCITY"), std::string::npos) << out;
}

// The stack as an operator runs it: the console on the launcher's terminal (a private tmux
// server here). It lists the four vehicles; Tab Tab selects pocket3; taking control (t, y)
// reaches pocket3 alone; q q ends the stack.
TEST(Swarm, TheConsoleOnTheTerminalListsAllFourAndTabSelectsTheOneKeysReach) {
  const std::string tmux = [] {
    std::string out;
    return ts::run({"/bin/sh", "-c", "command -v tmux"}, 10, &out) == 0 ? out.substr(0, out.find('\n')) : std::string();
  }();
  ASSERT_FALSE(tmux.empty()) << "tmux is required for this test (./edgeflight setup installs it)";
  const std::string socket = "ef_swarm_test_" + std::to_string(getpid());
  auto tmux_do = [&](std::vector<std::string> args, std::string* out = nullptr) {
    args.insert(args.begin(), {tmux, "-L", socket});
    return ts::run(args, 20, out);
  };
  auto screen = [&] {
    std::string out;
    tmux_do({"capture-pane", "-p", "-t", "gs"}, &out);
    return out;
  };
  struct KillServer {
    std::function<void()> fn;
    ~KillServer() { fn(); }
  } kill_server{[&] { tmux_do({"kill-server"}); }};
  const int domain = ts::unique_domain(220);
  swarm::SwarmProbe probe(domain, kVehicles);
  const RunDir run_dir_guard("swarm_tmux");
  const std::string& run_dir = run_dir_guard.path;
  ASSERT_EQ(tmux_do({"new-session", "-d", "-s", "gs", "-x", "140", "-y", "45",
                     "exec env TERM=screen " + ts::bin("efctl") + " launch " + ts::source_path("deploy/stacks/swarm.yaml") +
                         " --set domain=" + std::to_string(domain) + " --set out=" + run_dir}),
            0);
  auto wait_screen = [&](const std::vector<std::string>& all, double timeout_s) {
    for (int i = 0; i < static_cast<int>(timeout_s * 10); ++i) {
      const std::string s = screen();
      bool ok = true;
      for (const auto& want : all) ok = ok && s.find(want) != std::string::npos;
      if (ok) return true;
      probe.spin(0.1);
    }
    return false;
  };
  ASSERT_TRUE(wait_screen({"[pocket1 OK]", "[pocket2 OK]", "[pocket3 OK]", "[pocket4 OK]", "selected pocket1"}, 90))
      << screen();
  tmux_do({"send-keys", "-t", "gs", "Tab"});
  tmux_do({"send-keys", "-t", "gs", "Tab"});
  ASSERT_TRUE(wait_screen({"selected pocket3", ">[pocket3 OK]"}, 10)) << screen();
  tmux_do({"send-keys", "-t", "gs", "t"});  // asks for confirmation first; y confirms
  ASSERT_TRUE(wait_screen({"confirm TAKE-CONTROL of pocket3"}, 15)) << screen();
  tmux_do({"send-keys", "-t", "gs", "y"});
  ASSERT_TRUE(wait_screen({"control: THIS CONSOLE"}, 15)) << screen();
  probe.spin(1.0);
  for (const auto& n : kVehicles) {
    const std::string holder = probe.vehicle(n).status.control_holder().to_string();
    if (n == "pocket3") {
      EXPECT_EQ(holder.rfind("ground_console@", 0), 0u) << "pocket3 held by '" << holder << "'";
    } else {
      EXPECT_EQ(holder, "") << n << " was taken too";
      EXPECT_EQ(probe.vehicle(n).status.last_command_seq(), 0u) << n << " got a command";
    }
  }
  tmux_do({"send-keys", "-t", "gs", "q"});
  tmux_do({"send-keys", "-t", "gs", "q"});
  bool ended = false;  // the console's exit ends the stack, and the session with it
  for (int i = 0; i < 300 && !ended; ++i) {
    ended = tmux_do({"has-session", "-t", "gs"}) != 0;
    if (!ended) probe.spin(0.1);
  }
  EXPECT_TRUE(ended) << screen();
}

}  // namespace
}  // namespace edgeflight
