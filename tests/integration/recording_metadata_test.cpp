// What a recording says about itself (DDS domains 170-179): efctl record writes one Metadata
// record per process that answered (its configuration in force exactly as its --print-config
// prints it, its version, host and pid), for a process that started before the recorder and one
// that started after, plus the recorder's own record, the stack description and the flight script
// (also attached). efctl info shows them, and the official MCAP reader reads the same.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/print.hpp"
#include "edgeflight/mcap/mcap.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace fs = std::filesystem;
namespace mc = edgeflight::mcap;
namespace intro = edgeflight::introspection;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// What the service prints with `args` (e.g. --print-config, --version), as a user would see it.
std::string output_of(const std::vector<std::string>& args) {
  std::string out, err;
  EXPECT_EQ(ts::run(args, 60, &out, &err), 0) << err;
  return out;
}

// `text` as efctl info --metadata prints a multi-line value: each line indented by six spaces.
std::string indented(const std::string& text) {
  std::string out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t nl = std::min(text.find('\n', at), text.size());
    out += "      " + text.substr(at, nl - at) + "\n";
    at = nl + 1;
  }
  return out;
}

// Waits until the recorder's log names the configuration of every `nodes` entry.
bool wait_for_configs(ts::Process& rec, const std::vector<std::string>& nodes, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    bool all = true;
    for (const auto& n : nodes) all = all && contains(rec.err(), "record: configuration of pocket1/" + n + " ");
    if (all) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

const mc::MetadataRecord* find_record(const mc::FileRecords& r, const std::string& name) {
  for (const auto& m : r.metadata)
    if (m.name == name) return &m;
  return nullptr;
}

std::string json_string(const std::string& s) {
  intro::Value v;
  v.kind = intro::Value::Kind::kString;
  v.s = s;
  return intro::to_json(v);
}

}  // namespace

TEST(RecordingMetadata, EveryAnsweringProcessAndTheScriptAreInTheRecording) {
  const int dom = ts::unique_domain(170);
  const std::string d = std::to_string(dom);
  const fs::path dir = fs::temp_directory_path() / ("recording_metadata_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "flight.mcap";
  const std::string script = ts::source_path("deploy/launch/demo_flight.yaml");
  const fs::path stack = dir / "stack.yaml";
  std::ofstream(stack) << "processes:\n  controller_service: controller_service --domain " << d << "\n";
  // A configuration that differs from the defaults, so the recorded YAML is the one in force.
  const std::string config = ts::write_temp_file("metadata_controller.yaml", "controller:\n  guidance:\n    kp_per_s: 2.5\n");

  const std::vector<std::string> controller = {ts::bin("controller_service"), "--domain", d, "--config", config};
  const std::vector<std::string> edgeflow = {ts::bin("edgeflow_service"), "--domain", d};
  auto with = [](std::vector<std::string> a, const std::string& extra) {
    a.push_back(extra);
    return a;
  };
  const std::string controller_yaml = output_of(with(controller, "--print-config"));
  const std::string edgeflow_yaml = output_of(with(edgeflow, "--print-config"));
  ASSERT_TRUE(contains(controller_yaml, "kp_per_s: 2.5 ")) << controller_yaml;
  std::string controller_version = output_of({ts::bin("controller_service"), "--version"});
  std::string edgeflow_version = output_of({ts::bin("edgeflow_service"), "--version"});
  controller_version.erase(controller_version.find_last_not_of('\n') + 1);
  edgeflow_version.erase(edgeflow_version.find_last_not_of('\n') + 1);

  // The controller answers before the recorder exists (transient-local), EdgeFlow after it started.
  ts::Process ctl(controller);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ts::Process rec({ts::bin("efctl"), "record", "-o", file.string(), "--domain", d, "--topics", "control/status",
                   "--stack", stack.string(), "--script", script, "--log-level", "info"});
  ASSERT_TRUE(wait_for_configs(rec, {"controller"}, 30)) << rec.err();
  ts::Process ef(edgeflow);
  ASSERT_TRUE(wait_for_configs(rec, {"controller", "edgeflow_service"}, 30)) << rec.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  rec.signal(SIGINT);
  ASSERT_EQ(rec.wait(30), 0) << rec.err();
  EXPECT_TRUE(contains(rec.out(), "recorded the configuration of 2 processes")) << rec.out();
  ctl.signal(SIGINT);
  ef.signal(SIGINT);
  ctl.wait(20);
  ef.wait(20);

  mc::Reader reader;
  std::string error;
  ASSERT_TRUE(reader.open(file.string(), error)) << error;
  const mc::FileRecords records = reader.records();
  EXPECT_TRUE(records.used_index);
  EXPECT_TRUE(records.problems.empty());
  const auto* c = find_record(records, "config/pocket1/controller");
  const auto* e = find_record(records, "config/pocket1/edgeflow_service");
  ASSERT_NE(c, nullptr);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(c->metadata.at("yaml"), controller_yaml);
  EXPECT_EQ(e->metadata.at("yaml"), edgeflow_yaml);
  EXPECT_EQ(c->metadata.at("version"), controller_version);
  EXPECT_EQ(e->metadata.at("version"), edgeflow_version);
  EXPECT_EQ(c->metadata.at("pid"), std::to_string(ctl.pid()));
  EXPECT_EQ(e->metadata.at("pid"), std::to_string(ef.pid()));
  char host[256] = {0};
  ASSERT_EQ(gethostname(host, sizeof host - 1), 0);
  EXPECT_EQ(c->metadata.at("host"), host);
  const auto* own = find_record(records, "edgeflight");
  ASSERT_NE(own, nullptr);
  std::string efctl_version = output_of({ts::bin("efctl"), "--version"});
  efctl_version.erase(efctl_version.find_last_not_of('\n') + 1);
  EXPECT_EQ(own->metadata.at("version"), efctl_version);
  EXPECT_TRUE(contains(own->metadata.at("command"), "record -o " + file.string())) << own->metadata.at("command");
  EXPECT_EQ(own->metadata.at("host"), host);
  ASSERT_NE(find_record(records, "stack"), nullptr);
  EXPECT_EQ(find_record(records, "stack")->metadata.at("text"), read_text(stack));
  ASSERT_NE(find_record(records, "script"), nullptr);
  EXPECT_EQ(find_record(records, "script")->metadata.at("text"), read_text(script));
  ASSERT_EQ(records.attachments.size(), 1u);
  EXPECT_EQ(records.attachments[0].name, "demo_flight.yaml");
  EXPECT_EQ(records.attachments[0].media_type, "application/yaml");
  EXPECT_EQ(std::string(records.attachments[0].data.begin(), records.attachments[0].data.end()), read_text(script));

  // efctl info: names and keys on one line each; --metadata prints the YAML as --print-config did.
  std::string out, err;
  ASSERT_EQ(ts::run({ts::bin("efctl"), "info", file.string()}, 60, &out, &err), 0) << err;
  EXPECT_TRUE(contains(out, "  config/pocket1/controller\n")) << out;
  EXPECT_TRUE(contains(out, "  config/pocket1/edgeflow_service\n")) << out;
  EXPECT_TRUE(contains(out, "    version: " + controller_version + "\n")) << out;
  EXPECT_FALSE(contains(out, indented(controller_yaml))) << "values are cut to one line without --metadata";
  EXPECT_TRUE(contains(out, "attachments: 1\n")) << out;
  EXPECT_TRUE(contains(out, "demo_flight.yaml")) << out;
  EXPECT_TRUE(contains(out, "CRC ok")) << out;
  ASSERT_EQ(ts::run({ts::bin("efctl"), "info", file.string(), "--metadata"}, 60, &out, &err), 0) << err;
  EXPECT_TRUE(contains(out, "    yaml: |\n" + indented(controller_yaml))) << out;
  EXPECT_TRUE(contains(out, "    yaml: |\n" + indented(edgeflow_yaml))) << out;

  // The official MCAP reader (indexed and streaming) reads the same metadata and attachment.
  if (!fs::exists(ts::source_path("tests/interop/node_modules/@mcap/core")) ||
      std::system("node --version > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "node or tests/interop/node_modules missing (npm ci in tests/interop)";
  }
  std::ofstream expected(dir / "expected.json");
  expected << "[";
  bool first = true;
  reader.read([&](const mc::MessageView& m) {
    const auto v = intro::decode_cdr(intro::builtin_registry(), m.schema->name, m.data);
    EXPECT_TRUE(v.ok) << v.error;
    expected << (first ? "" : ",\n") << "{\"topic\":\"" << m.channel->topic << "\",\"log_time\":" << m.log_time_ns
             << ",\"publish_time\":" << m.publish_time_ns << ",\"value\":" << intro::to_json(v.value) << "}";
    first = false;
    return true;
  });
  expected << "]\n";
  expected.close();
  std::ofstream(dir / "records.json")
      << "{\"metadata\": [{\"name\": \"config/pocket1/controller\", \"values\": {\"yaml\": " << json_string(controller_yaml)
      << ", \"version\": " << json_string(controller_version) << ", \"pid\": \"" << ctl.pid() << "\"}},"
      << " {\"name\": \"config/pocket1/edgeflow_service\", \"values\": {\"yaml\": " << json_string(edgeflow_yaml)
      << "}}, {\"name\": \"script\", \"values\": {\"text\": " << json_string(read_text(script)) << "}}],"
      << " \"attachments\": [{\"name\": \"demo_flight.yaml\", \"media_type\": \"application/yaml\", \"file\": "
      << json_string(script) << "}]}\n";
  ASSERT_EQ(ts::run({"/usr/bin/env", "node", ts::source_path("tests/interop/verify_mcap.mjs"), file.string(),
                     (dir / "expected.json").string(), "--records", (dir / "records.json").string()},
                    300, &out, &err),
            0)
      << out << err;
  EXPECT_TRUE(contains(out, "1 attachments (demo_flight.yaml)")) << out;
  if (!::testing::Test::HasFailure() && std::getenv("EF_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir);
}
