// Multi-process tests of the runtime over real Fast DDS: separate publisher and subscriber
// processes, default transports (loopback UDP), UDP only and opt-in shared memory, transient-local
// late joiners, a stopped peer that must not take the others down, clean shutdown on SIGTERM
// without leftover shared memory, and efctl finding what runs on the domain.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;

namespace {

// Domains 10..29 belong to this binary.
int domain() { return ts::unique_domain(10); }

std::vector<std::string> node_args(const std::string& sub, int dom, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {ts::bin("ef_testnode"), sub, "--domain", std::to_string(dom)};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

void run_frame_transfer(const std::vector<std::string>& extra) {
  const int dom = domain();
  auto sub_args = node_args("frames-sub", dom, {"--count", "1000", "--timeout", "90", "--reliable"});
  sub_args.insert(sub_args.end(), extra.begin(), extra.end());
  auto pub_args = node_args("frames-pub", dom, {"--count", "1000", "--rate", "500", "--reliable"});
  pub_args.insert(pub_args.end(), extra.begin(), extra.end());
  ts::Process sub(sub_args);
  ts::Process pub(pub_args);
  const int sub_rc = sub.wait(120);
  const int pub_rc = pub.wait(30);
  EXPECT_EQ(sub_rc, 0) << "subscriber out: " << sub.out() << "\nerr: " << sub.err();
  EXPECT_EQ(pub_rc, 0) << "publisher out: " << pub.out() << "\nerr: " << pub.err();
  EXPECT_NE(sub.out().find("received=1000 bad=0 gaps=0 reordered=0 last_seq=999"), std::string::npos)
      << sub.out();
}

TEST(DdsIntegration, ThousandStereoFramesDefaultTransports) { run_frame_transfer({}); }

TEST(DdsIntegration, ThousandStereoFramesUdpOnly) {
  run_frame_transfer({"--profile", ts::source_path("deploy/profiles/udp_only.xml")});
}

TEST(DdsIntegration, ThousandStereoFramesSharedMemory) {
  run_frame_transfer({"--profile", ts::source_path("deploy/profiles/shared_memory.xml")});
}

// A publisher stopped (SIGSTOP) for 3 s while it streams frames: the subscriber lives on and
// gets frames again once the publisher resumes. With Fast DDS's shared memory on, a peer stopped
// while holding a port mutex makes the others abort ("Interprocess mutex timeout"); the default
// transports must not share that fate.
TEST(DdsIntegration, StoppedPeerDoesNotTakeTheOthersDown) {
  const int dom = domain();
  ts::Process sub(node_args("frames-sub", dom, {"--count", "0"}));
  ts::Process pub(node_args("frames-pub", dom, {"--count", "0", "--rate", "200"}));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_TRUE(ts::mapped_shm_files(sub.pid()).empty()) << "the default transports map shared memory";
  for (int i = 0; i < 3; ++i) {
    pub.signal(SIGSTOP);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    pub.signal(SIGCONT);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ASSERT_TRUE(sub.running()) << "subscriber died while the publisher was stopped: " << sub.err();
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  sub.signal(SIGTERM);
  pub.signal(SIGTERM);
  EXPECT_EQ(sub.wait(20), 0) << sub.err();
  EXPECT_EQ(pub.wait(20), 0) << pub.err();
  EXPECT_NE(sub.out().find("bad=0"), std::string::npos) << sub.out();
  EXPECT_EQ(sub.out().find("received=0 "), std::string::npos) << sub.out();
}

TEST(DdsIntegration, BestEffortFramesArriveIntactAndInOrder) {
  const int dom = domain();
  ts::Process sub(node_args("frames-sub", dom, {"--count", "0"}));
  ts::Process pub(node_args("frames-pub", dom, {"--count", "0", "--rate", "100"}));
  std::this_thread::sleep_for(std::chrono::seconds(3));
  sub.signal(SIGTERM);
  EXPECT_EQ(sub.wait(20), 0) << sub.err();
  pub.signal(SIGTERM);
  EXPECT_EQ(pub.wait(20), 0) << pub.err();
  const std::string out = sub.out();
  EXPECT_NE(out.find("bad=0"), std::string::npos) << out;
  EXPECT_NE(out.find("reordered=0"), std::string::npos) << out;
  EXPECT_EQ(out.find("received=0 "), std::string::npos) << out;
}

TEST(DdsIntegration, LateJoinerGetsLastStateSample) {
  const int dom = domain();
  ts::Process pub(node_args("state-pub", dom, {"--value", "4242"}));
  // Let the sample be written long before the subscriber exists.
  for (int i = 0; i < 200 && pub.out().find("state published") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::string out, err;
  const int rc = ts::run(node_args("state-sub", dom, {"--value", "4242", "--timeout", "20"}), 40, &out, &err);
  EXPECT_EQ(rc, 0) << out << err;
  EXPECT_NE(out.find("state received seq=4242"), std::string::npos) << out;
  pub.signal(SIGTERM);
  EXPECT_EQ(pub.wait(20), 0);
}

TEST(DdsIntegration, SigtermExitsCleanlyAndRemovesSharedMemory) {
  const int dom = domain();
  const std::vector<std::string> shm = {"--profile", ts::source_path("deploy/profiles/shared_memory.xml")};
  auto sub_args = node_args("frames-sub", dom, {"--count", "0"});
  auto pub_args = node_args("frames-pub", dom, {"--count", "0", "--rate", "50"});
  sub_args.insert(sub_args.end(), shm.begin(), shm.end());
  pub_args.insert(pub_args.end(), shm.begin(), shm.end());
  ts::Process sub(sub_args);
  ts::Process pub(pub_args);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  auto files = ts::mapped_shm_files(sub.pid());
  const auto pub_files = ts::mapped_shm_files(pub.pid());
  files.insert(files.end(), pub_files.begin(), pub_files.end());
  ASSERT_FALSE(files.empty()) << "the shared-memory profile maps no shared memory?";
  sub.signal(SIGTERM);
  pub.signal(SIGTERM);
  EXPECT_EQ(sub.wait(20), 0) << sub.err();
  EXPECT_EQ(pub.wait(20), 0) << pub.err();
  for (const auto& f : files) {
    EXPECT_FALSE(std::filesystem::exists(f)) << f << " left behind";
  }
}

TEST(DdsIntegration, EfctlTopicsAndEchoFindThePublisher) {
  const int dom = domain();
  ts::Process pub(node_args("state-pub", dom, {"--value", "77"}));
  std::string out, err;
  int rc = ts::run({ts::bin("efctl"), "topics", "--domain", std::to_string(dom), "--duration", "2.5"}, 30, &out, &err);
  EXPECT_EQ(rc, 0) << err;
  EXPECT_NE(out.find("pocket1/control/status"), std::string::npos) << out;
  EXPECT_NE(out.find("edgeflight::msg::ControllerStatus"), std::string::npos) << out;
  EXPECT_NE(out.find("edgeflight/heartbeat"), std::string::npos) << out;
  EXPECT_NE(out.find("pocket1/testnode_state"), std::string::npos) << out;

  rc = ts::run({ts::bin("efctl"), "echo", "control/status", "--domain", std::to_string(dom), "--count", "1",
                "--json", "--wait", "10", "--timeout", "20"},
               40, &out, &err);
  EXPECT_EQ(rc, 0) << err;
  EXPECT_NE(out.find("\"seq\":77"), std::string::npos) << out;
  EXPECT_NE(out.find("\"mode\":\"MODE_HOVER\""), std::string::npos) << out;

  rc = ts::run({ts::bin("efctl"), "echo", "pocket1/control/status", "--domain", std::to_string(dom), "--count",
                "1", "--wait", "10", "--timeout", "20"},
               40, &out, &err);
  EXPECT_EQ(rc, 0) << err;
  EXPECT_NE(out.find("last_command_seq: 7"), std::string::npos) << out;
  pub.signal(SIGTERM);
  EXPECT_EQ(pub.wait(20), 0);
}

TEST(DdsIntegration, EfctlHzMeasuresRate) {
  const int dom = domain();
  ts::Process pub(node_args("frames-pub", dom, {"--count", "0", "--rate", "50"}));
  std::string out, err;
  const int rc = ts::run({ts::bin("efctl"), "hz", "hw/stereo_frame", "--domain", std::to_string(dom), "--duration",
                          "4", "--period", "1"},
                         40, &out, &err);
  EXPECT_EQ(rc, 0) << err;
  // Parse the last report's rate; a loaded CI machine may be off a little, not by a factor.
  const auto p = out.rfind("rate ");
  ASSERT_NE(p, std::string::npos) << out;
  const double hz = std::stod(out.substr(p + 5));
  EXPECT_GT(hz, 35.0) << out;
  EXPECT_LT(hz, 65.0) << out;
  EXPECT_NE(out.find("stamp age"), std::string::npos) << out;
  pub.signal(SIGTERM);
  EXPECT_EQ(pub.wait(20), 0);
}

TEST(DdsIntegration, BadInputGivesOneLineErrors) {
  std::string out, err;
  int rc = ts::run({ts::bin("ef_testnode"), "frames-sub", "--bogus"}, 10, &out, &err);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("--bogus"), std::string::npos) << err;
  rc = ts::run({ts::bin("ef_testnode"), "frames-sub", "--profile", "/nonexistent.xml"}, 10, &out, &err);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("/nonexistent.xml"), std::string::npos) << err;
  rc = ts::run({ts::bin("efctl"), "topics", "--domain", "999"}, 10, &out, &err);
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("999"), std::string::npos) << err;
  rc = ts::run({ts::bin("efctl"), "echo", "nothing/here", "--domain", std::to_string(domain()), "--wait", "0.5"}, 20,
               &out, &err);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(err.find("no writer on topic 'nothing/here'"), std::string::npos) << err;
  rc = ts::run({ts::bin("efctl"), "frobnicate"}, 10, &out, &err);
  EXPECT_EQ(rc, 2);
}

TEST(DdsIntegration, BadVehicleNameIsAStartupError) {
  std::string out, err;
  const int rc = ts::run(node_args("state-pub", domain(), {"--vehicle", "bad/name"}), 10, &out, &err);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(err.find("vehicle name 'bad/name'"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

}  // namespace
