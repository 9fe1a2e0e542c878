// `efctl calibrate stereo` and `--board FILE` in efctl flow / eval, through ef_offline_cli (the
// same add_commands efctl uses), on a synthetic stereo-board take whose disparity offset, heights
// and motion are known.
#include <gtest/gtest.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "edgeflight/config/param.hpp"
#include "edgeflight/dataset/image_io.hpp"
#include "edgeflight/edgeflow/board_file.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;
namespace ef = edgeflight::edgeflow;

namespace {

using edgeflight::offline::test::CliRun;
using edgeflight::offline::test::run;
using edgeflight::offline::test::work_dir;

int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// The synthetic take: 24 frames at 10 Hz, raw disparity kDisparity px (left x - right x), the
// scene moving (+1, +1) px per frame in the image; OptiTrack at 50 Hz says the board moves along
// world (+X, +Z) (so the image-axis map is a rotation by 180 deg) at height kHeightEarly for the
// first kEarlyFrames frames, then kHeightLate. Images are PNG in N.bmp (the loader reads by content).
constexpr int kDisparity = 10;
constexpr int kFrames = 24;
constexpr int kEarlyFrames = 8;
constexpr double kDt = 0.1;
const double kFocalPx = 64.0 / std::tan(57.4 * M_PI / 360.0);
const double kHeightEarly = 0.06 * kFocalPx / (kDisparity - 2.0);  // offset 2 px
const double kHeightLate = 0.06 * kFocalPx / (kDisparity - 1.0);   // offset 1 px

fs::path synthetic_take() {
  static const fs::path d = [] {
    const fs::path dir = work_dir() / "board_take";
    fs::create_directories(dir);
    edgeflight::dataset::GrayImage photo;
    std::string err;
    if (!edgeflight::dataset::read_image("/usr/lib/python3/dist-packages/skimage/data/brick.png", photo, err)) return fs::path();
    std::ofstream stamps(dir / "%i.bmp.tme");
    for (int k = 0; k < kFrames; ++k) {
      edgeflight::dataset::GrayImage g;
      g.width = 256;
      g.height = 96;
      g.pixels.resize(256 * 96);
      for (int y = 0; y < 96; ++y) {
        const auto row = static_cast<std::size_t>((150 - k + y) * photo.width);
        for (int x = 0; x < 128; ++x) {
          g.pixels[static_cast<std::size_t>(y * 256 + 128 + x)] = photo.pixels[row + static_cast<std::size_t>(200 - k + x)];
          g.pixels[static_cast<std::size_t>(y * 256 + x)] =
              photo.pixels[row + static_cast<std::size_t>(200 - k + kDisparity + x)];
        }
      }
      if (!edgeflight::dataset::write_png((dir / (std::to_string(k + 1) + ".bmp")).string(), g, err)) return fs::path();
      stamps << 1.0 + kDt * k << '\n';
    }
    // One image pixel per frame at the late height, in metres per second.
    const double v = kHeightLate * (57.4 * M_PI / 180.0 / 128.0) / kDt;
    std::ofstream pos(dir / "position.dat");
    for (int i = 0; i <= 50 * 3; ++i) {
      const double t = 0.9 + 0.02 * i;
      const double h = t < 1.0 + kDt * (kEarlyFrames - 0.5) ? kHeightEarly : kHeightLate;
      pos << t << '\t' << 1000 + i << '\t' << v * t << '\t' << h << '\t' << v * t << "\t0\t0\t0\n";
    }
    return dir;
  }();
  return d;
}

#define REQUIRE_TAKE()                                                       \
  const fs::path take = synthetic_take();                                    \
  ASSERT_FALSE(take.empty()) << "the synthetic take could not be written (python3-skimage's brick.png, " \
                                "which ./edgeflight setup installs, or the work folder)"

ef::BoardInfo read_board(const fs::path& file, ef::Config& config) { return ef::apply_board_file(file.string(), config); }

// First "height_m" of the per-frame rows of `efctl flow --json`.
double first_height(const std::string& json) {
  const auto p = json.find("\"height_m\":", json.find("\"rows\""));
  return p == std::string::npos ? NAN : std::strtod(json.c_str() + p + 11, nullptr);
}

}  // namespace

TEST(CalibrateStereo, OptitrackGivesTheOffsetAndTheAxisMapping) {
  REQUIRE_TAKE();
  const fs::path out = work_dir() / "whole.yaml";
  const CliRun r = run("calibrate stereo " + take.string() + " --known-height optitrack -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("disparity offset"), std::string::npos) << r.out;
  ef::Config c;
  const ef::BoardInfo b = read_board(out, c);
  EXPECT_NEAR(c.disparity_offset_px, 1.0, 0.1);  // the median: most frames are at the late height
  EXPECT_GE(b.frames, kFrames - 2);
  EXPECT_LT(b.disparity_offset_spread_px, 0.6);
  EXPECT_EQ(b.source, "board_take (optitrack, whole take)");
  EXPECT_EQ(b.date.size(), 10u);
  EXPECT_GE(b.mapping.frames, kFrames - 4);
  EXPECT_FALSE(b.mapping.reflected);
  EXPECT_GT(std::abs(b.mapping.angle_deg), 175.0) << b.mapping.angle_deg;
  EXPECT_LT(b.mapping.residual_m_s, 0.01);
  // Only the first 0.5 s: the early height, so the other offset.
  const fs::path early = work_dir() / "early.yaml";
  const CliRun e = run("calibrate stereo " + take.string() + " --known-height optitrack --first-s 0.5 -o " + early.string());
  ASSERT_EQ(e.code, 0) << e.err;
  ef::Config ce;
  const ef::BoardInfo be = read_board(early, ce);
  EXPECT_NEAR(ce.disparity_offset_px, 2.0, 0.1);
  EXPECT_LE(be.frames, 6);
  EXPECT_LE(be.mapping.frames, 5);
  EXPECT_EQ(be.source, "board_take (optitrack, first 0.5 s)");
}

TEST(CalibrateStereo, KnownHeightHasNoMapping) {
  REQUIRE_TAKE();
  const fs::path out = work_dir() / "known.yaml";
  const CliRun r = run("calibrate stereo " + take.string() + " --known-height " + std::to_string(kHeightEarly) +
                       " -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  ef::Config c;
  const ef::BoardInfo b = read_board(out, c);
  EXPECT_NEAR(c.disparity_offset_px, 2.0, 0.1);
  EXPECT_EQ(b.frames, kFrames);
  EXPECT_EQ(b.mapping.frames, 0);
}

TEST(CalibrateStereo, BadInputIsOneLineAndNonZero) {
  REQUIRE_TAKE();
  const std::string o = " -o " + (work_dir() / "bad_out.yaml").string();
  const fs::path mono = work_dir() / "mono";
  fs::create_directories(mono);
  std::string err;
  edgeflight::dataset::GrayImage g;
  g.width = 128;
  g.height = 96;
  g.pixels.assign(128 * 96, 7);
  ASSERT_TRUE(edgeflight::dataset::write_png((mono / "a.png").string(), g, err)) << err;
  std::ofstream(mono / "stamps.txt") << "0\n";
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"calibrate stereo /nonexistent/take --known-height optitrack" + o, "no such directory"},
      {"calibrate stereo " + take.string() + " --known-height -1" + o, "neither a positive height"},
      {"calibrate stereo " + take.string() + " --known-height optitrack --first-s 0" + o, "--first-s"},
      {"calibrate stereo " + mono.string() + " --known-height 1" + o, "not a stereo sequence"},
      {"calibrate stereo " + take.string() + " --known-height 1 -o /nonexistent/dir/b.yaml", "cannot open for writing"},
  };
  for (const Case& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << " -> " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << c.args << " -> " << r.err;
  }
  EXPECT_NE(run("calibrate stereo " + take.string() + o).code, 0);  // --known-height is required
}

// The file's offset is what scales the stereo height: the right one gives the late height, a
// wrong one (the early part's) a different height.
TEST(BoardFile, FlowUsesTheFilesOffset) {
  REQUIRE_TAKE();
  std::ofstream(work_dir() / "one.yaml") << "board: {name: test}\nedgeflow: {disparity_offset_px: 1.0}\n";
  std::ofstream(work_dir() / "two.yaml") << "board: {name: test}\nedgeflow: {disparity_offset_px: 2.0}\n";
  const CliRun one = run("flow " + take.string() + " --json --board " + (work_dir() / "one.yaml").string());
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NEAR(first_height(one.out), kHeightLate, 0.02 * kHeightLate);
  EXPECT_NE(one.err.find("(board file "), std::string::npos) << one.err;
  const CliRun two = run("flow " + take.string() + " --json --board " + (work_dir() / "two.yaml").string());
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_NEAR(first_height(two.out), kHeightEarly, 0.02 * kHeightEarly);
  // --disparity-offset still overrides the file.
  const CliRun over = run("flow " + take.string() + " --json --disparity-offset 2 --board " + (work_dir() / "one.yaml").string());
  ASSERT_EQ(over.code, 0) << over.err;
  EXPECT_NEAR(first_height(over.out), kHeightEarly, 0.02 * kHeightEarly);
}

TEST(BoardFile, EvalUsesTheFilesOffsetAndSaysSo) {
  REQUIRE_TAKE();
  std::ofstream(work_dir() / "eval_one.yaml") << "board: {name: test, source: here}\nedgeflow: {disparity_offset_px: 1.0}\n";
  std::ofstream(work_dir() / "eval_off.yaml") << "board: {name: test}\nedgeflow: {disparity_offset_px: 5.0}\n";
  // --calibration own: the 2.4 s take is too short for the session protocol's 10 s window.
  const CliRun own = run("eval --no-lk --calibration own " + take.string());
  ASSERT_EQ(own.code, 0) << own.err;
  EXPECT_NE(own.out.find("calibrated on its own truth"), std::string::npos) << own.out;
  const CliRun one = run("eval --no-lk --calibration own --json " + take.string() + " --board " + (work_dir() / "eval_one.yaml").string());
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.out.find("\"disparity_offset_px\":1,"), std::string::npos) << one.out;
  const CliRun off = run("eval --no-lk --calibration own --json " + take.string() + " --board " + (work_dir() / "eval_off.yaml").string());
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_NE(off.out.find("\"disparity_offset_px\":5,"), std::string::npos) << off.out;
  const auto mse_x = [](const std::string& json) {
    const auto p = json.find("\"mse_x\":");
    return std::strtod(json.c_str() + p + 8, nullptr);
  };
  EXPECT_GT(mse_x(off.out), 2.0 * mse_x(one.out)) << one.out << "\n" << off.out;
  const CliRun text = run("eval --no-lk --calibration own " + take.string() + " --board " + (work_dir() / "eval_one.yaml").string());
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("disparity offset (board file " + (work_dir() / "eval_one.yaml").string() + ": here"),
            std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("offset 1.000 px (board file)"), std::string::npos) << text.out;
}

TEST(BoardFile, MalformedFileIsOneLineAndNonZero) {
  REQUIRE_TAKE();
  struct Case {
    std::string name, text, needle;
  };
  const std::vector<Case> cases = {
      {"no_board.yaml", "edgeflow: {disparity_offset_px: 1}\n", "not a board file"},
      {"typo.yaml", "board: {name: x, frame: 3}\nedgeflow: {disparity_offset_px: 1}\n", "unknown key(s): board.frame"},
      {"other.yaml", "board: {name: x}\nnode: {use_gyro: false}\n", "unknown key(s): node"},
      {"type.yaml", "board: {name: x}\nedgeflow: {disparity_offset_px: one}\n", "edgeflow.disparity_offset_px"},
      {"range.yaml", "board: {name: x, mapping: {yaw_sign: 2}}\n", "board.mapping.yaw_sign: value 2 outside"},
      {"syntax.yaml", "board: [\n", "YAML syntax error"},
      {"no_offset.yaml", "board: {name: x}\n", "no edgeflow.disparity_offset_px"},
  };
  for (const Case& c : cases) {
    const fs::path f = work_dir() / c.name;
    std::ofstream(f) << c.text;
    for (const std::string cmd : {"flow", "eval --no-lk"}) {
      const CliRun r = run(cmd + " " + take.string() + " --board " + f.string());
      EXPECT_NE(r.code, 0) << cmd << " " << c.name;
      EXPECT_NE(r.err.find(c.needle), std::string::npos) << cmd << " " << c.name << " -> " << r.err;
      EXPECT_NE(r.err.find(f.string()), std::string::npos) << cmd << " " << c.name << " -> " << r.err;
      EXPECT_EQ(line_count(r.err), 1) << cmd << " " << c.name << " -> " << r.err;
    }
  }
  const CliRun missing = run("flow " + take.string() + " --board " + (work_dir() / "missing.yaml").string());
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("cannot be opened"), std::string::npos) << missing.err;
}

// What calibrate writes reads back to the same values (and only the board's Config key changes).
TEST(BoardFile, WrittenFileReadsBack) {
  ef::BoardInfo b;
  b.name = "board \"A\"";
  b.source = "take3 (optitrack, whole take)";
  b.date = "2026-12-18";
  b.frames = 310;
  b.disparity_offset_spread_px = 0.21;
  b.mapping = {.frames = 300, .angle_deg = -92.5, .reflected = true, .yaw_sign = -1, .residual_m_s = 0.04};
  ef::Config written;
  written.disparity_offset_px = -3.8343952249;
  written.half_window = 5;  // not a board key: not in the file
  const std::string text = ef::board_file_yaml(b, written);
  EXPECT_EQ(text.find("half_window"), std::string::npos) << text;
  ef::Config back;
  const ef::BoardInfo rb = ef::apply_board_text(text, "printed", back);
  EXPECT_EQ(rb, b);
  EXPECT_EQ(back.disparity_offset_px, written.disparity_offset_px);
  ef::Config expected;
  expected.disparity_offset_px = written.disparity_offset_px;
  EXPECT_EQ(back, expected);
  // A failed file leaves the configuration as it was.
  ef::Config kept;
  kept.disparity_offset_px = 0.5;
  EXPECT_THROW(ef::apply_board_text("board: {}\nedgeflow: {disparity_offset_px: 1, serch: 2}\n", "bad", kept),
               edgeflight::config::ConfigError);
  EXPECT_EQ(kept.disparity_offset_px, 0.5);
}
