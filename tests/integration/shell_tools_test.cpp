// efctl pub / nodes / echo --field --csv / report --json --csv against real processes (DDS domains
// 210-219): what pub sends arrives with exactly the values given, --count/--rate give the count, a
// bad value exits 2 naming the field, nodes lists the running processes, and report's JSON and CSV
// carry the numbers of its text report on the same recording; under DDS Security pub follows the grants.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace fs = std::filesystem;

namespace {

int domain() { return ts::unique_domain(210); }

std::vector<std::string> efctl(std::vector<std::string> args, int dom) {
  args.insert(args.begin(), ts::bin("efctl"));
  args.push_back("--domain");
  args.push_back(std::to_string(dom));
  return args;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Waits until `p` printed `what` on stdout (true) or `timeout_s` passed.
bool wait_for_output(ts::Process& p, const std::string& what, double timeout_s) {
  for (int i = 0; i < static_cast<int>(timeout_s * 50); ++i) {
    if (p.out().find(what) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

TEST(ShellTools, PubVelocityReferenceArrivesWithExactlyTheValues) {
  const int dom = domain();
  ts::Process echo(efctl({"echo", "ground/velocity_reference", "--field", "v_B_m_s[0]", "--field", "v_B_m_s.1",
                          "--field", "v_B_m_s[2]", "--field", "ttl_s", "--field", "issuer", "--field", "seq",
                          "--field", "stamp_ns", "--csv", "--count", "4", "--wait", "30", "--timeout", "60"},
                         dom));
  std::string out, err;
  const std::uint64_t before_ns = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(ts::run(efctl({"pub", "ground/velocity_reference",
                           R"({"v_B_m_s": [0.5, -0.25, 0.001], "ttl_s": 1.5, "issuer": "shell gs"})", "--rate", "5",
                           "--count", "4", "--wait", "30"},
                          dom),
                    60, &out, &err),
            0)
      << out << err;
  const double pub_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(echo.wait(60), 0) << echo.out() << echo.err();
  const auto rows = lines_of(echo.out());
  ASSERT_EQ(rows.size(), 5u) << echo.out();
  EXPECT_EQ(rows[0], "v_B_m_s[0],v_B_m_s.1,v_B_m_s[2],ttl_s,issuer,seq,stamp_ns");
  std::uint64_t last_stamp = before_ns;
  for (int k = 1; k <= 4; ++k) {
    const std::string prefix = "0.5,-0.25,0.001,1.5,shell gs," + std::to_string(k) + ",";
    ASSERT_EQ(rows[k].substr(0, prefix.size()), prefix) << rows[k];
    // stamp_ns was not given: the time of sending, increasing.
    const std::uint64_t stamp = std::stoull(rows[k].substr(prefix.size()));
    EXPECT_GT(stamp, last_stamp);
    last_stamp = stamp;
  }
  // Four samples at 5 Hz take three periods.
  EXPECT_GE(pub_s, 0.6);
  EXPECT_EQ(lines_of(out).size(), 4u) << out;
}

TEST(ShellTools, PubCommandByEnumNameWithGivenSeq) {
  const int dom = domain();
  ts::Process echo(efctl({"echo", "pocket1/ground/command", "--field", "kind", "--field", "issuer", "--field", "seq",
                          "--csv", "--count", "3", "--wait", "30", "--timeout", "60"},
                         dom));
  std::string out, err;
  ASSERT_EQ(ts::run(efctl({"pub", "pocket1/ground/command", "kind: CMD_HOVER\nissuer: gs2\nseq: 41", "--count", "3",
                           "--rate", "20", "--wait", "30", "--quiet"},
                          dom),
                    60, &out, &err),
            0)
      << err;
  EXPECT_EQ(out, "");
  ASSERT_EQ(echo.wait(60), 0) << echo.err();
  EXPECT_EQ(echo.out(), "kind,issuer,seq\nCMD_HOVER,gs2,41\nCMD_HOVER,gs2,42\nCMD_HOVER,gs2,43\n");
}

TEST(ShellTools, BadValuesExit2NamingTheField) {
  const int dom = domain();
  struct Case {
    std::vector<std::string> args;
    std::string error;
  };
  const std::vector<Case> cases = {
      {{"ground/velocity_reference", "{v_B_m_s: [0, fast, 0]}"},
       "efctl pub: v_B_m_s[1]: expected a number, got fast\n"},
      {{"ground/velocity_reference", "{speed: 1}"},
       "efctl pub: speed: unknown field of edgeflight::msg::VelocityReference (fields: stamp_ns, seq, v_B_m_s, ttl_s, "
       "issuer)\n"},
      {{"ground/command", "{seq: 5000000000}"},
       "efctl pub: seq: 5000000000 is out of range for unsigned long (0..4294967295)\n"},
      {{"ground/command", "{kind: CMD_FLY}"},
       "efctl pub: kind: unknown edgeflight::msg::CommandKind CMD_FLY (one of CMD_ARM, CMD_DISARM, CMD_ENGAGE, "
       "CMD_HOVER, CMD_LAND, CMD_TAKE_CONTROL, CMD_KILL)\n"},
      {{"ground/command", "{issuer: " + std::string(64, 'x') + "}"},
       "efctl pub: issuer: string of 64 characters is over its bound of 63\n"},
      {{"ground/command", "{}", "--type", "Heartbeat"},
       "efctl pub: topic 'pocket1/ground/command' carries edgeflight::msg::Command, not edgeflight::msg::Heartbeat\n"},
      // A shell must not speak for a process about itself (a dead node shown alive, a false config).
      {{"edgeflight/heartbeat", "{vehicle: pocket1, node: controller, state: NODE_ACTIVE}"},
       "efctl pub: 'edgeflight/heartbeat' is written only by the process it describes\n"},
      {{"edgeflight/node_info", "{vehicle: pocket1, node: controller}"},
       "efctl pub: 'edgeflight/node_info' is written only by the process it describes\n"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"pub"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"--wait", "1"});
    std::string out, err;
    EXPECT_EQ(ts::run(efctl(args, dom), 30, &out, &err), 2) << c.args[1];
    EXPECT_EQ(err, c.error);
    EXPECT_EQ(out, "");
  }
  // A well-formed value with nobody listening is a different failure, after the bounded wait.
  std::string out, err;
  EXPECT_EQ(ts::run(efctl({"pub", "ground/command", "{kind: CMD_HOVER}", "--wait", "1"}, dom), 30, &out, &err), 1);
  EXPECT_NE(err.find("no reader matched on 'pocket1/ground/command'"), std::string::npos) << err;
  // echo: a bad field path is an error before anything is printed.
  ts::Process pub(efctl({"pub", "ground/velocity_reference", "{ttl_s: 1}", "--count", "0", "--rate", "10",
                         "--wait", "60", "--quiet"},
                        dom));
  EXPECT_EQ(ts::run(efctl({"echo", "ground/velocity_reference", "--field", "v_B_m_s[3]", "--csv", "--wait", "30", "--timeout", "20"}, dom),
                    60, &out, &err),
            2);
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "efctl echo: field 'v_B_m_s[3]': index 3 past the end of v_B_m_s (3 elements)\n");
}

TEST(ShellTools, NodesListsTheRunningProcesses) {
  const int dom = domain();
  ts::Process state({ts::bin("ef_testnode"), "state-pub", "--domain", std::to_string(dom)});
  ASSERT_TRUE(wait_for_output(state, "state published", 30)) << state.err();
  // A participant without a heartbeat: an efctl echo waiting for a writer that never comes.
  ts::Process echo(efctl({"echo", "hw/imu", "--wait", "60"}, dom));
  std::string out, err;
  ASSERT_EQ(ts::run(efctl({"nodes", "--duration", "4"}, dom), 60, &out, &err), 0) << err;
  const auto rows = lines_of(out);
  ASSERT_GE(rows.size(), 3u) << out;
  EXPECT_EQ(rows[0].substr(0, 4), "NODE");
  bool found_state = false, found_echo = false;
  for (const auto& r : rows) {
    std::istringstream in(r);
    std::string name, st, pid;
    in >> name >> st >> pid;
    if (name == "pocket1/testnode_state") {
      found_state = true;
      EXPECT_TRUE(st == "STARTING" || st == "ACTIVE") << r;
      EXPECT_EQ(pid, std::to_string(state.pid())) << r;
    }
    if (name == "pocket1/efctl_echo") {
      found_echo = true;
      EXPECT_NE(r.find("(no heartbeat)"), std::string::npos) << r;
    }
    EXPECT_EQ(name.find("efctl_nodes"), std::string::npos) << "nodes lists itself: " << r;
  }
  EXPECT_TRUE(found_state) << out;
  EXPECT_TRUE(found_echo) << out;
}

// A recording made of efctl pub samples: estimates (0.6, -0.1) at 20 Hz while references
// (0.5, -0.25) with a 1 s TTL go out at 10 Hz, so the tracking RMS is 0.1 / 0.15 m/s exactly.
TEST(ShellTools, ReportJsonAndCsvCarryTheTextReportsNumbers) {
  const int dom = domain();
  const fs::path dir = fs::temp_directory_path() / ("ef_shell_tools_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "pub.mcap").string();
  ts::Process rec(efctl({"record", "-o", file, "--topics", "control/velocity", "--topics",
                         "ground/velocity_reference", "--duration", "14"},
                        dom));
  ts::Process refs(efctl({"pub", "ground/velocity_reference", "{v_B_m_s: [0.5, -0.25, 0], ttl_s: 1, issuer: t}",
                          "--rate", "10", "--count", "50", "--wait", "30", "--quiet"},
                         dom));
  std::string out, err;
  ASSERT_EQ(ts::run(efctl({"pub", "control/velocity", "{v_B_m_s: [0.6, -0.1, 0], valid: true}", "--rate", "20",
                           "--count", "60", "--wait", "30", "--quiet"},
                          dom),
                    60, &out, &err),
            0)
      << err;
  EXPECT_EQ(refs.wait(60), 0) << refs.err();
  ASSERT_EQ(rec.wait(60), 0) << rec.err();

  std::string text, json, csv;
  ASSERT_EQ(ts::run({ts::bin("efctl"), "report", file}, 60, &text, &err), 0) << err;
  ASSERT_EQ(ts::run({ts::bin("efctl"), "report", file, "--json"}, 60, &json, &err), 0) << err;
  ASSERT_EQ(ts::run({ts::bin("efctl"), "report", file, "--csv"}, 60, &csv, &err), 0) << err;
  const YAML::Node j = YAML::Load(json);
  ASSERT_TRUE(j.IsMap()) << json;
  const auto estimates = j["counts"]["estimates"].as<std::size_t>();
  const auto references = j["counts"]["references"].as<std::size_t>();
  EXPECT_GT(estimates, 30u) << json;
  EXPECT_GT(references, 10u) << json;
  char line[160];
  std::snprintf(line, sizeof line, "report %s: %zu estimates, 0 truth samples, %zu references, 0 set-points\n",
                file.c_str(), estimates, references);
  EXPECT_EQ(text.rfind(line, 0), 0u) << text << "\n" << json;
  EXPECT_TRUE(j["estimate_vs_truth"].IsNull());
  EXPECT_TRUE(j["touchdowns"].IsNull());
  EXPECT_EQ(j["latency"].size(), 0u);
  ASSERT_TRUE(j["tracking"].IsMap()) << json;
  const auto tracked = j["tracking"]["estimates"].as<std::size_t>();
  const double rms_x = j["tracking"]["axes"]["vx"]["rms_m_s"].as<double>();
  const double rms_y = j["tracking"]["axes"]["vy"]["rms_m_s"].as<double>();
  EXPECT_GT(tracked, 10u);
  EXPECT_NEAR(rms_x, 0.1, 1e-12);
  EXPECT_NEAR(rms_y, 0.15, 1e-12);
  std::snprintf(line, sizeof line, "tracking error vs reference (%zu estimates with a live reference):\n  vx: RMS %.4f m/s\n"
                "  vy: RMS %.4f m/s\n", tracked, rms_x, rms_y);
  EXPECT_NE(text.find(line), std::string::npos) << line << "\n" << text;

  // CSV: the same figures, one per row.
  const auto rows = lines_of(csv);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0], "section,axis,metric,value");
  auto cell = [&](const std::string& key) {
    for (const auto& r : rows)
      if (r.rfind(key + ",", 0) == 0) return r.substr(key.size() + 1);
    return std::string("(missing)");
  };
  EXPECT_EQ(cell("counts,,estimates"), std::to_string(estimates));
  EXPECT_EQ(cell("counts,,references"), std::to_string(references));
  EXPECT_EQ(cell("tracking,,estimates"), std::to_string(tracked));
  EXPECT_EQ(std::stod(cell("tracking,vx,rms_m_s")), rms_x);
  EXPECT_EQ(std::stod(cell("tracking,vy,rms_m_s")), rms_y);
  EXPECT_EQ(cell("estimate_vs_truth,,pairs"), "0");
  fs::remove_all(dir);
}

// Under DDS Security (deploy/security/make-pki.sh) pub is a participant like any other: the ground
// role's grant lets it write a Command, the viewer's does not (one line, exit 1).
TEST(ShellTools, PubUnderDdsSecurityFollowsTheGrants) {
  const int dom = domain();
  const fs::path pki = fs::temp_directory_path() / ("ef_shell_tools_pki_" + std::to_string(::getpid()));
  fs::remove_all(pki);
  std::string out, err;
  ASSERT_EQ(ts::run({"/bin/bash", ts::source_path("deploy/security/make-pki.sh"), pki.string(), "--days", "2"}, 120,
                    &out, &err),
            0)
      << out << err;
  ts::Process echo(efctl({"echo", "ground/command", "--field", "kind", "--field", "issuer", "--csv", "--count", "1",
                          "--wait", "30", "--timeout", "60", "--security", (pki / "recorder").string()},
                         dom));
  EXPECT_EQ(ts::run(efctl({"pub", "ground/command", "{kind: CMD_LAND, issuer: secured gs}", "--wait", "30",
                           "--security", (pki / "ground").string()},
                          dom),
                    60, &out, &err),
            0)
      << err;
  ASSERT_EQ(echo.wait(60), 0) << echo.err();
  EXPECT_EQ(echo.out(), "kind,issuer\nCMD_LAND,secured gs\n");
  EXPECT_EQ(ts::run(efctl({"pub", "ground/command", "{kind: CMD_LAND, issuer: v}", "--wait", "2", "--security",
                           (pki / "viewer").string()},
                          dom),
                    60, &out, &err),
            1);
  EXPECT_NE(err.find("efctl pub: cannot create a writer for 'pocket1/ground/command'"), std::string::npos) << err;
  fs::remove_all(pki);
}
