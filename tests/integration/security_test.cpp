// DDS Security end to end, every part its own process (domains 120-129): the stack secured with
// the PKI of deploy/security/make-pki.sh flies a scripted flight, and nobody without the right
// credentials gets in — a participant without credentials sees no one and its commands and
// references change nothing, the viewer reads telemetry but may not create a reference writer,
// an expired identity cannot start and an impostor signed by another CA sees no one.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;
namespace fs = std::filesystem;

namespace {

class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(fs::temp_directory_path() / ("ef_security_test_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    std::string out, err;
    const int rc = ts::run({"/bin/bash", ts::source_path("deploy/security/make-pki.sh"), pki(), "--days", "2",
                            "--test-identities"},
                           120, &out, &err);
    ASSERT_EQ(rc, 0) << out << err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string pki() { return *dir_ + "/pki"; }
  static std::string role(const std::string& r) { return pki() + "/" + r; }

  static std::string* dir_;
};
std::string* SecurityTest::dir_ = nullptr;

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// An in-process participant of the test, without heartbeat; `security` empty: no credentials.
runtime::NodeOptions test_participant(const std::string& name, int domain, const std::string& security) {
  runtime::NodeOptions o;
  o.name = name;
  o.domain_id = domain;
  o.heartbeat_period_s = 0;
  o.security = security;
  return o;
}

TEST_F(SecurityTest, ABadSecurityDirectoryIsAStartUpErrorNamingTheFile) {
  const std::string d = std::to_string(ts::unique_domain(120));
  std::string out, err;
  EXPECT_NE(ts::run({ts::bin("controller_service"), "--domain", d, "--security", role("pilot")}, 30, &out, &err), 0);
  EXPECT_TRUE(contains(err, role("pilot") + "' is not a directory")) << err;

  const std::string partial = *dir_ + "/partial";
  fs::create_directories(partial + "/air");
  fs::copy_file(pki() + "/identity_ca.cert.pem", partial + "/identity_ca.cert.pem");
  EXPECT_NE(ts::run({ts::bin("efctl"), "topics", "--domain", d, "--security", partial + "/air"}, 30, &out, &err), 0);
  EXPECT_TRUE(contains(err, partial + "/permissions_ca.cert.pem")) << err;
}

TEST_F(SecurityTest, SecuredStackFliesAndRefusesEveryoneWithoutTheRightCredentials) {
  const int dom = ts::unique_domain(120);
  const std::string d = std::to_string(dom);
  const std::string script = *dir_ + "/flight.yaml";
  {
    std::ofstream f(script);
    f << "name: secured\nsteps:\n"
         "  - {t: 0, command: arm}\n"
         "  - {t: 1, command: engage}\n"
         "  - {t: 1, velocity: [0.0, 0.0]}\n"
         "  - {t: 3, velocity: [0.0, 0.3]}\n"
         "  - {t: 10, velocity: [0.0, 0.0]}\n"
         "  - {t: 12, velocity: [0.0, 0.0]}\n";
  }

  // The test's own eyes on the vehicle: the recorder identity, which may read everything.
  runtime::Node observer(test_participant("security_observer", dom, role("recorder")));
  struct Truth {
    std::uint64_t t_ns;
    double vx, vy;
  };
  std::vector<Truth> truth;
  std::vector<msg::VelocityReference> refs;
  std::vector<msg::FlightMode> modes_before_ground;  // every mode reported before the real console ran
  bool ground_started = false;
  msg::ControllerStatus status;
  bool have_status = false;
  observer.subscribe<msg::GroundTruth>(observer.topic(runtime::topic::kGroundTruth), runtime::QosPreset::kSensor,
                                       [&](const msg::GroundTruth& g, const runtime::SampleMeta&) {
    truth.push_back({g.stamp_ns(), g.v_B_m_s()[0], g.v_B_m_s()[1]});
  });
  observer.subscribe<msg::VelocityReference>(observer.topic(runtime::topic::kVelocityReference),
                                             runtime::QosPreset::kCommand,
                                             [&](const msg::VelocityReference& r, const runtime::SampleMeta&) { refs.push_back(r); });
  observer.subscribe<msg::ControllerStatus>(observer.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                            [&](const msg::ControllerStatus& s, const runtime::SampleMeta&) {
    status = s;
    have_status = true;
    if (!ground_started) modes_before_ground.push_back(s.mode());
  });
  auto spin_s = [&](double s) { observer.executor().spin_for(static_cast<std::uint64_t>(s * 1e9)); };

  const std::vector<std::string> air = {"--domain", d, "--security", role("air")};
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  ts::Process sim(with({ts::bin("hw_bridge"), "sim", "--seed", "7"}, air));
  ts::Process flow(with({ts::bin("edgeflow_service")}, air));
  ts::Process ctrl(with({ts::bin("controller_service")}, air));
  // Authentication handshakes (PKI-DH between every pair of participants) take seconds on a loaded
  // machine: wait for the first status instead of a fixed time.
  const std::uint64_t t_start = runtime::monotonic_ns();
  for (int i = 0; i < 300 && !have_status; ++i) spin_s(0.1);
  ASSERT_TRUE(have_status) << "the secured observer never heard the secured controller in 30 s\n" << ctrl.err();
  std::printf("secured controller heard after %.1f s\n", static_cast<double>(runtime::monotonic_ns() - t_start) * 1e-9);
  spin_s(2);  // the other secured participants finish theirs
  ASSERT_EQ(status.mode(), msg::MODE_DISARMED);

  // --- Strangers, while the vehicle waits disarmed --------------------------------------------
  // Without credentials: discovery shows no EdgeFlight participant, echo finds no writer.
  ts::Process topics_plain({ts::bin("efctl"), "topics", "--domain", d, "--duration", "6", "--json"});
  ts::Process echo_plain({ts::bin("efctl"), "echo", "hw/imu", "--domain", d, "--count", "1", "--wait", "5"});
  // The viewer reads telemetry.
  ts::Process echo_viewer({ts::bin("efctl"), "echo", "hw/imu", "--domain", d, "--count", "5", "--wait", "15",
                           "--timeout", "25", "--json", "--security", role("viewer")});
  // An impostor "air" signed by another CA starts (its tree trusts that CA) and sees no one.
  ts::Process topics_rogue({ts::bin("efctl"), "topics", "--domain", d, "--duration", "5", "--json", "--security",
                            role("rogue/air")});
  ts::Process echo_rogue({ts::bin("efctl"), "echo", "control/status", "--domain", d, "--count", "1", "--wait", "5",
                          "--security", role("rogue/air")});
  // The viewer may not command: a console with its identity cannot create its writers.
  ts::Process console_viewer({ts::bin("ground_console"), "--script", script, "--headless", "--domain", d,
                              "--security", role("viewer")});

  // A participant without credentials sends the console's own arm / engage / reference
  // messages blindly for 4 s: nothing may match them, nothing may change.
  {
    runtime::Node stranger(test_participant("stranger", dom, ""));
    auto& cmd = stranger.advertise<msg::Command>(stranger.topic(runtime::topic::kCommand), runtime::QosPreset::kCommand);
    auto& ref = stranger.advertise<msg::VelocityReference>(stranger.topic(runtime::topic::kVelocityReference),
                                                           runtime::QosPreset::kCommand);
    int stranger_status = 0;
    stranger.subscribe<msg::ControllerStatus>(stranger.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                              [&](const msg::ControllerStatus&, const runtime::SampleMeta&) { ++stranger_status; });
    std::uint32_t seq = 1;
    const std::uint64_t start_ns = runtime::monotonic_ns();
    const std::size_t truth_from = truth.size();
    while (runtime::monotonic_ns() - start_ns < 4'000'000'000ull) {
      msg::Command c;
      c.stamp_ns(runtime::realtime_ns());
      c.seq(seq);
      c.kind(seq % 2 == 1 ? msg::CMD_ARM : msg::CMD_ENGAGE);
      c.issuer("stranger");
      cmd.publish(c);
      msg::VelocityReference r;
      r.stamp_ns(runtime::realtime_ns());
      r.seq(seq);
      r.v_B_m_s({0.0, 0.3, 0.0});
      r.ttl_s(0.5);
      ref.publish(r);
      ++seq;
      stranger.executor().spin_for(50'000'000);
      spin_s(0.05);
    }
    spin_s(1);
    EXPECT_EQ(cmd.matched(), 0) << "an authenticated reader matched an unauthenticated command writer";
    EXPECT_EQ(ref.matched(), 0);
    EXPECT_EQ(stranger_status, 0) << "an unauthenticated reader got the controller's status";
    EXPECT_TRUE(refs.empty()) << "the secured observer received a stranger's reference";
    ASSERT_GT(truth.size(), truth_from + 100) << "ground truth stopped while the stranger was at work";
    // The stranger asked for 0.3 m/s sideways; a disarmed vehicle only drifts.
    double sum_vy = 0;
    for (std::size_t i = truth_from; i < truth.size(); ++i) sum_vy += truth[i].vy;
    EXPECT_LT(std::abs(sum_vy / static_cast<double>(truth.size() - truth_from)), 0.1)
        << "the vehicle followed the stranger's reference";
  }

  // A viewer's own attempt to write a reference, in process: access control refuses the writer.
  {
    runtime::Node viewer(test_participant("viewer_writer", dom, role("viewer")));
    try {
      viewer.advertise<msg::VelocityReference>(viewer.topic(runtime::topic::kVelocityReference), runtime::QosPreset::kCommand);
      ADD_FAILURE() << "the viewer identity created a reference writer";
    } catch (const std::runtime_error& e) {
      EXPECT_TRUE(contains(e.what(), "permissions")) << e.what();
    }
  }

  // The expired identity cannot even start.
  std::string out, err;
  EXPECT_NE(ts::run({ts::bin("efctl"), "echo", "hw/imu", "--domain", d, "--count", "1", "--wait", "3", "--security",
                     role("expired")},
                    30, &out, &err),
            0);
  EXPECT_TRUE(contains(err, "cannot create a DDS participant")) << err;

  for (int i = 0; i < 300 && (topics_plain.running() || echo_plain.running() || echo_viewer.running() ||
                              topics_rogue.running() || echo_rogue.running() || console_viewer.running());
       ++i) {
    spin_s(0.1);
  }
  // Participant announcements (SPDP: name, GUID, locators) go out in clear by the design of
  // DDS-Security, so an outsider does list the secured participants; what it must not get is
  // any of their topics, which endpoint discovery (encrypted, and only after authentication)
  // would have shown.
  auto topics_of = [](const std::string& json) {
    const auto at = json.find("\"topics\":");
    return at == std::string::npos ? std::string() : json.substr(at);
  };
  auto shows_a_vehicle_topic = [](const std::string& topics) {
    for (const char* w : {"hw/imu", "hw/stereo_frame", "hw/ground_truth", "edgeflow/flow", "control/velocity",
                          "control/attitude_setpoint"}) {
      if (contains(topics, w)) return true;
    }
    return false;
  };
  ASSERT_EQ(topics_plain.wait(5), 0) << topics_plain.err();
  // The control: the plain tool's discovery works, it heard the participants announce themselves.
  EXPECT_TRUE(contains(topics_plain.out(), "pocket1/controller")) << topics_plain.out();
  EXPECT_FALSE(shows_a_vehicle_topic(topics_of(topics_plain.out())))
      << "a plain participant discovered the vehicle's topics:\n" << topics_plain.out();
  EXPECT_NE(echo_plain.wait(5), 0) << "a plain participant read the IMU:\n" << echo_plain.out();
  EXPECT_EQ(echo_viewer.wait(5), 0) << echo_viewer.err();
  EXPECT_TRUE(contains(echo_viewer.out(), "gyro_rad_s")) << echo_viewer.out();
  ASSERT_EQ(topics_rogue.wait(5), 0) << topics_rogue.err();
  EXPECT_FALSE(shows_a_vehicle_topic(topics_of(topics_rogue.out())))
      << "the impostor discovered the vehicle's topics:\n" << topics_rogue.out();
  EXPECT_NE(echo_rogue.wait(5), 0) << "the impostor read the controller status:\n" << echo_rogue.out();
  EXPECT_NE(console_viewer.wait(5), 0) << "a console with the viewer identity ran:\n" << console_viewer.out();
  // It stops at its first writer: the heartbeat, which the viewer may not send either.
  EXPECT_TRUE(contains(console_viewer.err(), "cannot create a writer")) << console_viewer.err();
  EXPECT_TRUE(contains(console_viewer.err(), "permissions")) << console_viewer.err();

  ASSERT_FALSE(modes_before_ground.empty());
  for (const auto m : modes_before_ground) {
    EXPECT_EQ(m, msg::MODE_DISARMED) << "the controller left DISARMED before the genuine console flew";
  }
  EXPECT_TRUE(refs.empty());

  // --- The genuine ground station flies the script ----------------------------------------------
  ground_started = true;
  // The console gives up on a vehicle it has not found (heartbeat received, command readers
  // matched) within console.script_wait_s. Its handshake with the controller, the last of the
  // pairs to authenticate after the failed ones above, once took 31 s on a loaded CI machine
  // (Fast DDS 2.9 resends a handshake on a fixed timer and has no setting for it): this test is
  // about who may fly, not how fast a handshake is, so it waits longer than the 30 s default.
  const std::string console_config = *dir_ + "/console.yaml";
  {
    std::ofstream f(console_config);
    f << "console:\n  script_wait_s: 120\n";
  }
  ts::Process gs({ts::bin("ground_console"), "--script", script, "--headless", "--domain", d, "--security",
                  role("ground"), "--config", console_config});
  for (int i = 0; i < 1800 && gs.running(); ++i) spin_s(0.1);
  ASSERT_EQ(gs.wait(1), 0) << gs.out() << gs.err();
  EXPECT_EQ(status.mode(), msg::MODE_VELOCITY) << "mode while the secured ground station was alive";
  ASSERT_FALSE(refs.empty()) << "the observer saw none of the genuine console's references";

  // Tracking in the second half of the sideways step (script t = 3..10 s; the references start
  // with the t = 1 step, and the simulator stamps truth on the same wall clock).
  const double t0_ns = static_cast<double>(refs.front().stamp_ns());
  double sum_vy = 0, sum_vx = 0;
  int n = 0;
  for (const auto& s : truth) {
    const double t = (static_cast<double>(s.t_ns) - t0_ns) * 1e-9;
    if (t >= 4.5 && t <= 8.5) {
      sum_vx += s.vx;
      sum_vy += s.vy;
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(sum_vy / n, 0.3, 0.07) << "sideways step, secured";
  EXPECT_NEAR(sum_vx / n, 0.0, 0.07);

  for (auto* p : {&sim, &flow, &ctrl}) {
    p->signal(SIGTERM);
    EXPECT_EQ(p->wait(20), 0) << p->err();
  }
}

}  // namespace
