// ROS 2 wire mode against real processes (DDS domains 190-199), without ROS 2 installed: a stack
// started with --ros2 (and EF_ROS2=1) announces ROS 2's names in discovery, `efctl record --ros2`
// records it, and Foxglove's ROS 2 decoders with the generated edgeflight_msgs .msg files decode
// every recorded sample to exactly what its OMG-IDL decoder gives (tests/interop/verify_ros2.mjs).
// A ROS 2-mode process and a normal-mode one never match.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace fs = std::filesystem;

namespace {

int domain() { return ts::unique_domain(190); }

std::vector<std::string> efctl(std::vector<std::string> args) {
  args.insert(args.begin(), ts::bin("efctl"));
  return args;
}

bool have_node() {
  return fs::exists(ts::source_path("tests/interop/node_modules/@foxglove/rosmsg2-serialization")) &&
         std::system("node --version > /dev/null 2>&1") == 0;
}

fs::path package_dir() { return fs::path(ts::bin("efctl")).parent_path().parent_path() / "ros2" / "edgeflight_msgs"; }

int verify(const fs::path& file, const fs::path& package, std::string& out) {
  std::string err;
  const int rc = ts::run({"/usr/bin/env", "node", ts::source_path("tests/interop/verify_ros2.mjs"), file.string(),
                          package.string()},
                         300, &out, &err);
  out += err;
  return rc;
}

// The "name" and "types" of every topic in `efctl topics --json` output, as "name [type]" strings.
std::vector<std::string> topic_entries(const std::string& json) {
  std::vector<std::string> out;
  const std::regex entry(R"re(\{"name":"([^"]+)","types":\["([^"]+)"\])re");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), entry); it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[1].str() + " [" + (*it)[2].str() + "]");
  }
  return out;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

class Ros2Test : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ros2_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure() && std::getenv("EF_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir_);
  }
  fs::path dir_;
};

TEST_F(Ros2Test, StackUnderRos2NamesIsRecordedAndDecodedByRos2Decoders) {
  const std::string d = std::to_string(domain());
  const fs::path script = dir_ / "script.yaml";
  {
    std::ofstream f(script);
    f << "name: ros2 test\nsteps:\n  - {t: 0, command: arm}\n  - {t: 2, command: engage}\n"
         "  - {t: 2, velocity: [0.1, -0.2]}\n  - {t: 5, command: hover}\n  - {t: 7, command: land}\n";
  }
  // Both ways to switch: the option, and the environment a launch sets once.
  const std::map<std::string, std::string> ros2_env = {{"EF_ROS2", "1"}};
  ts::Process sim({ts::bin("hw_bridge"), "sim", "--ros2", "--domain", d, "--log-level", "warn"});
  ts::Process flow({ts::bin("edgeflow_service"), "--domain", d, "--log-level", "warn"}, ros2_env);
  ts::Process ctl({ts::bin("controller_service"), "--ros2", "--domain", d, "--log-level", "warn"});

  // (a) Discovery shows ROS 2's names, and only those.
  std::string out, err;
  ASSERT_EQ(ts::run(efctl({"topics", "--ros2", "--json", "--domain", d, "--duration", "4"}), 60, &out, &err), 0) << err;
  const auto topics = topic_entries(out);
  for (const char* t : {"rt/pocket1/hw/imu [edgeflight_msgs::msg::dds_::ImuSample_]",
                        "rt/pocket1/hw/stereo_frame [edgeflight_msgs::msg::dds_::StereoFrame_]",
                        "rt/pocket1/edgeflow/flow [edgeflight_msgs::msg::dds_::EdgeFlowResult_]",
                        "rt/pocket1/control/status [edgeflight_msgs::msg::dds_::ControllerStatus_]",
                        "rt/edgeflight/heartbeat [edgeflight_msgs::msg::dds_::Heartbeat_]"}) {
    EXPECT_TRUE(contains(topics, t)) << t << " not in " << out;
  }
  for (const auto& t : topics) EXPECT_EQ(t.rfind("rt/", 0), 0u) << t;

  // (b) Recorded in ROS 2 mode, with a console (also in ROS 2 mode) sending commands and references.
  const fs::path file = dir_ / "ros2.mcap";
  ts::Process rec(efctl({"record", "--ros2", "-o", file.string(), "--domain", d, "--log-level", "info"}));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ts::Process gs({ts::bin("ground_console"), "--script", script.string(), "--headless", "--domain", d,
                  "--log-level", "warn"},
                 ros2_env);
  EXPECT_EQ(gs.wait(60), 0) << gs.err();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  rec.signal(SIGINT);
  ASSERT_EQ(rec.wait(30), 0) << rec.err();
  for (const char* t : {"edgeflight/heartbeat", "pocket1/hw/imu", "pocket1/hw/stereo_frame", "pocket1/hw/ground_truth",
                        "pocket1/edgeflow/flow", "pocket1/control/velocity", "pocket1/control/attitude_setpoint",
                        "pocket1/control/status", "pocket1/ground/command", "pocket1/ground/velocity_reference"}) {
    EXPECT_NE(rec.err().find(std::string("record: ") + t + " ["), std::string::npos) << t << "\n" << rec.err();
  }
  if (!have_node()) GTEST_SKIP() << "node or tests/interop/node_modules missing (npm ci --prefix tests/interop)";
  ASSERT_EQ(verify(file, package_dir(), out), 0) << out;
  for (const char* t : {"pocket1/hw/stereo_frame [edgeflight_msgs/msg/StereoFrame]",
                        "pocket1/control/status [edgeflight_msgs/msg/ControllerStatus]",
                        "pocket1/ground/command [edgeflight_msgs/msg/Command]",
                        "pocket1/ground/velocity_reference [edgeflight_msgs/msg/VelocityReference]",
                        "edgeflight/heartbeat [edgeflight_msgs/msg/Heartbeat]"}) {
    EXPECT_NE(out.find(std::string("OK ") + t), std::string::npos) << t << "\n" << out;
  }

  // The check can fail: a .msg whose layout differs from the IDL's (the enum as uint64) is caught.
  const fs::path bad = dir_ / "bad_package";
  fs::copy(package_dir(), bad, fs::copy_options::recursive);
  {
    std::ifstream in(bad / "msg" / "Command.msg");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto p = text.find("uint32 kind");
    ASSERT_NE(p, std::string::npos) << text;
    text.replace(p, 11, "uint64 kind");
    std::ofstream(bad / "msg" / "Command.msg") << text;
  }
  EXPECT_NE(verify(file, bad, out), 0) << out;
  EXPECT_NE(out.find("pocket1/ground/command"), std::string::npos) << out;
}

TEST_F(Ros2Test, Ros2AndNormalModeDoNotMatch) {
  const std::string d = std::to_string(domain());
  std::string out, err;
  {
    ts::Process sim({ts::bin("hw_bridge"), "sim", "--ros2", "--domain", d, "--log-level", "warn"});
    EXPECT_NE(ts::run(efctl({"echo", "hw/imu", "--count", "1", "--domain", d, "--wait", "4"}), 60, &out, &err), 0);
    EXPECT_NE(err.find("no writer on topic 'hw/imu'"), std::string::npos) << err;
    ASSERT_EQ(ts::run(efctl({"echo", "hw/imu", "--ros2", "--count", "1", "--domain", d, "--wait", "10"}), 60, &out, &err), 0)
        << err;
    EXPECT_NE(out.find("--- pocket1/hw/imu [edgeflight::msg::ImuSample]"), std::string::npos) << out;
  }
  const std::string d2 = std::to_string(domain());
  ts::Process sim({ts::bin("hw_bridge"), "sim", "--domain", d2, "--log-level", "warn"});
  EXPECT_NE(ts::run(efctl({"echo", "hw/imu", "--count", "1", "--domain", d2, "--wait", "4"}), 60, &out, &err,
                    {{"EF_ROS2", "1"}}),
            0);
  EXPECT_NE(err.find("ROS 2 wire names: looked for 'rt/pocket1/hw/imu'"), std::string::npos) << err;
  ASSERT_EQ(ts::run(efctl({"echo", "hw/imu", "--count", "1", "--domain", d2, "--wait", "10"}), 60, &out, &err), 0) << err;
}

// The permissions make-pki.sh writes allow ROS 2 names too: a secured air process publishes under
// them (its heartbeat is refused otherwise, and it does not start) and a viewer reads them.
TEST_F(Ros2Test, SecuredStackUnderRos2Names) {
  const std::string pki = (dir_ / "pki").string();
  std::string out, err;
  ASSERT_EQ(ts::run({"/bin/bash", ts::source_path("deploy/security/make-pki.sh"), pki, "--days", "2"}, 120, &out, &err), 0)
      << err;
  const std::string d = std::to_string(domain());
  ts::Process sim({ts::bin("hw_bridge"), "sim", "--ros2", "--domain", d, "--security", pki + "/air", "--log-level", "warn"});
  for (const char* topic : {"edgeflight/heartbeat", "hw/imu"}) {
    ASSERT_EQ(ts::run(efctl({"echo", topic, "--ros2", "--count", "1", "--domain", d, "--wait", "30", "--security",
                             pki + "/viewer"}),
                      90, &out, &err),
              0)
        << topic << ": " << err << "\nhw_bridge: " << sim.err();
  }
  EXPECT_TRUE(sim.running()) << sim.err();
}

TEST_F(Ros2Test, BadEnvironmentValueIsBadUsage) {
  std::string out, err;
  EXPECT_EQ(ts::run({ts::bin("edgeflow_service"), "--print-config"}, 30, &out, &err, {{"EF_ROS2", "maybe"}}), 2);
  EXPECT_NE(err.find("EF_ROS2='maybe'"), std::string::npos) << err;
}

}  // namespace
