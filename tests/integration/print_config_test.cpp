// Every executable's --print-config: it runs (exit 0, no DDS participant needed), what it prints
// is YAML that --config accepts, and feeding it back prints the same text again; options that
// override keys show in the print; a bad value names its full key path.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "edgeflight/dataset/image_io.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  static const fs::path d = fs::temp_directory_path() / ("ef_print_config_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

// A two-frame folder sequence (efctl flow needs the image size to fit its configuration).
std::string tiny_sequence() {
  const fs::path d = temp_dir() / "seq";
  fs::create_directories(d);
  std::ofstream stamps(d / "stamps.txt");
  for (int k = 0; k < 2; ++k) {
    edgeflight::dataset::GrayImage g;
    g.width = 128;
    g.height = 96;
    g.pixels.resize(128 * 96);
    for (std::size_t i = 0; i < g.pixels.size(); ++i) g.pixels[i] = static_cast<std::uint8_t>((i * 37 + k) & 0xFF);
    std::string err;
    EXPECT_TRUE(edgeflight::dataset::write_png((d / ("img" + std::to_string(k) + ".png")).string(), g, err)) << err;
    stamps << 0.04 * k << '\n';
  }
  return d.string();
}

struct Printed {
  int rc = -1;
  std::string out, err;
};

Printed print(std::vector<std::string> argv) {
  argv.push_back("--print-config");
  Printed p;
  p.rc = ts::run(argv, 60, &p.out, &p.err);
  return p;
}

// Prints, feeds the print back with --config (without the overriding options), prints again.
void expect_round_trip(const std::string& name, const std::vector<std::string>& argv,
                       const std::vector<std::string>& base_argv, const std::string& must_contain) {
  SCOPED_TRACE(name);
  const Printed first = print(argv);
  ASSERT_EQ(first.rc, 0) << first.err;
  EXPECT_FALSE(first.out.empty());
  EXPECT_NE(first.out.find(must_contain), std::string::npos) << first.out;
  const std::string file = write_temp(name + ".yaml", first.out);
  std::vector<std::string> again = base_argv;
  again.insert(again.end(), {"--config", file});
  const Printed second = print(again);
  ASSERT_EQ(second.rc, 0) << second.err;
  EXPECT_EQ(second.out, first.out);
}

TEST(PrintConfig, EveryExecutableRoundTrips) {
  const std::string hw = ts::bin("hw_bridge");
  const std::string seq = tiny_sequence();
  expect_round_trip("sim", {hw, "sim", "--seed", "5"}, {hw, "sim"}, "  seed: 5  #");
  expect_round_trip("dataset", {hw, "dataset", seq, "--rate", "2", "--loop"}, {hw, "dataset", seq}, "  rate: 2.0  #");
  expect_round_trip("v4l2", {hw, "v4l2", "--device", "/dev/video7", "--stereo"}, {hw, "v4l2"},
                    "  device: \"/dev/video7\"  #");
  expect_round_trip("edgeflow_service", {ts::bin("edgeflow_service")}, {ts::bin("edgeflow_service")},
                    "edgeflow:\n  max_width: 640  #");
  expect_round_trip("controller_service", {ts::bin("controller_service")}, {ts::bin("controller_service")},
                    "controller:\n  camera:\n    width_px: 128  #");
  expect_round_trip("ground_console", {ts::bin("ground_console"), "--ttl", "0.8"}, {ts::bin("ground_console")},
                    "  ttl_s: 0.8  #");
  expect_round_trip("efctl_flow", {ts::bin("efctl"), "flow", seq, "--half-window", "6"}, {ts::bin("efctl"), "flow", seq},
                    "  half_window: 6  #");
  expect_round_trip("efctl_eval", {ts::bin("efctl"), "eval", seq}, {ts::bin("efctl"), "eval", seq}, "edgeflow:\n");
}

TEST(PrintConfig, SimDefaultFileIsAccepted) {
  const Printed p = print({ts::bin("hw_bridge"), "sim", "--config", ts::source_path("deploy/config/sim_default.yaml")});
  EXPECT_EQ(p.rc, 0) << p.err;
}

TEST(PrintConfig, BadValuesNameTheirFullKeyPath) {
  const std::string flow_cfg = write_temp("bad_flow.yaml", "node:\n  camera:\n    width_px: 2\n");
  Printed p = print({ts::bin("edgeflow_service"), "--config", flow_cfg});
  EXPECT_EQ(p.rc, 1);
  EXPECT_NE(p.err.find("node.camera.width_px: value 2 outside allowed range [8, 4096]"), std::string::npos) << p.err;
  const std::string ctl_cfg = write_temp("bad_ctl.yaml", "controller:\n  modes:\n    flow_timeout_s: 20\n");
  p = print({ts::bin("controller_service"), "--config", ctl_cfg});
  EXPECT_EQ(p.rc, 1);
  EXPECT_NE(p.err.find("controller.modes.flow_timeout_s: value 20 outside allowed range [0.01, 10]"), std::string::npos)
      << p.err;
  const std::string sim_cfg = write_temp("bad_sim.yaml", "camera:\n  fov_x_rad: 0.001\n");
  p = print({ts::bin("hw_bridge"), "sim", "--config", sim_cfg});
  EXPECT_EQ(p.rc, 1);
  EXPECT_NE(p.err.find("camera.fov_x_rad: value 0.001 outside allowed range"), std::string::npos) << p.err;
  const std::string typo = write_temp("typo.yaml", "fleet:\n  stale_after: 3\n");
  p = print({ts::bin("ground_console"), "--config", typo});
  EXPECT_EQ(p.rc, 1);
  EXPECT_NE(p.err.find("unknown key(s): fleet.stale_after"), std::string::npos) << p.err;
  p = print({ts::bin("hw_bridge"), "v4l2"});
  EXPECT_EQ(p.rc, 1);
  EXPECT_NE(p.err.find("v4l2.device"), std::string::npos) << p.err;
}

}  // namespace
