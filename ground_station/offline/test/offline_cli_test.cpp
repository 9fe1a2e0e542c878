// Command-level tests: ef_offline_cli (the same add_commands efctl uses) on crafted and real data.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "edgeflight/dataset/image_io.hpp"
#include "edgeflight/testsupport/require_dataset.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;

namespace {

using edgeflight::offline::test::CliRun;
using edgeflight::offline::test::run;
using edgeflight::offline::test::slurp;
using edgeflight::offline::test::work_dir;

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> v;
  std::string f;
  std::istringstream in(line);
  while (std::getline(in, f, ',')) v.push_back(f);
  if (!line.empty() && line.back() == ',') v.emplace_back();
  return v;
}

const char* kHeader =
    "t,flow_x_px,flow_y_px,div_x,div_y,height_m,vx_m_s,vy_m_s,quality_x,quality_y,horizon_x,horizon_y,compute_us";

fs::path dataset_root() { return edgeflight::testsupport::dataset_dir(); }

// A mono generic folder: 128x96 crops of a real photo moving +dx px per frame (content toward +x).
fs::path make_moving_folder(const std::string& name, int frames, int dx, bool corrupt_one) {
  const fs::path d = work_dir() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  edgeflight::dataset::GrayImage photo;
  std::string err;
  if (!edgeflight::dataset::read_image("/usr/lib/python3/dist-packages/skimage/data/gravel.png", photo, err)) {
    // Fallback texture when skimage is missing: seeded noise, blurred.
    photo.width = photo.height = 512;
    photo.pixels.resize(512 * 512);
    std::mt19937 rng(1);
    for (auto& p : photo.pixels) p = static_cast<std::uint8_t>(rng() & 0xFF);
  }
  std::ofstream stamps(d / "stamps.txt");
  for (int k = 0; k < frames; ++k) {
    edgeflight::dataset::GrayImage g;
    g.width = 128;
    g.height = 96;
    g.pixels.resize(128 * 96);
    const int x0 = 300 - k * dx;  // window moves left -> content moves right
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x)
        g.pixels[static_cast<std::size_t>(y * 128 + x)] = photo.pixels[static_cast<std::size_t>((100 + y) * photo.width + x0 + x)];
    const fs::path p = d / ("img" + std::to_string(k) + ".png");
    EXPECT_TRUE(edgeflight::dataset::write_png(p.string(), g, err)) << err;
    stamps << 0.04 * k << '\n';
  }
  if (corrupt_one) std::ofstream(d / "img3.png", std::ios::trunc) << "\x89PNG garbage";
  return d;
}

// The first `frames` frames of a recorded take (its stamps and whole OptiTrack log) as a new take
// folder `name`; the right camera (the LEFT half of each side-by-side BMP) moved by
// `right_shift_px` columns (content toward +x), which moves the raw disparity by -right_shift_px:
// a board with another disparity offset over the same scene.
fs::path make_take_piece(const std::string& take, const std::string& name, int frames, int right_shift_px) {
  const fs::path src = dataset_root() / take;
  const fs::path d = work_dir() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  std::ifstream tme(src / "%i.bmp.tme");
  std::ofstream out(d / "%i.bmp.tme");
  std::string line;
  for (int k = 1; k <= frames && std::getline(tme, line); ++k) {
    out << line << '\n';
    std::ifstream in(src / (std::to_string(k) + ".bmp"), std::ios::binary);
    std::string bmp((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto u8 = [&bmp](std::size_t i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(bmp[i])); };
    const std::size_t data = u8(10) | u8(11) << 8 | u8(12) << 16 | u8(13) << 24;  // 8-bit, 256 wide: no row padding
    for (std::size_t row = data; row + 256 <= bmp.size(); row += 256) {
      for (int x = 127; x >= 0; --x) bmp[row + x] = bmp[row + std::clamp(x - right_shift_px, 0, 127)];
    }
    std::ofstream(d / (std::to_string(k) + ".bmp"), std::ios::binary) << bmp;
  }
  fs::copy_file(src / "position.dat", d / "position.dat");
  return d;
}

// The number after "key": in JSON text, from position `from` on (NaN if absent or null).
double json_value(const std::string& json, const std::string& key, std::size_t from = 0) {
  const auto k = json.find("\"" + key + "\":", from);
  if (k == std::string::npos) return NAN;
  const char* text = json.c_str() + k + key.size() + 3;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  return end == text ? NAN : v;
}

}  // namespace

TEST(FlowHistograms, KnownShiftTextAndJson) {
  // prev: smooth texture; cur = prev moved by +2 bins.
  std::mt19937 rng(5);
  std::vector<int> base(140);
  for (int& v : base) v = static_cast<int>(rng() % 400);
  std::vector<int> smooth(136);
  for (std::size_t i = 0; i < smooth.size(); ++i) smooth[i] = base[i] + base[i + 1] + base[i + 2] + base[i + 3];
  std::ofstream p(work_dir() / "prev.txt"), c(work_dir() / "cur.txt");
  for (int x = 0; x < 128; ++x) p << smooth[static_cast<std::size_t>(x + 2)] << (x % 10 == 9 ? "\n" : ", ");
  for (int x = 0; x < 128; ++x) c << smooth[static_cast<std::size_t>(x)] << ' ';
  p.close();
  c.close();
  const std::string files = (work_dir() / "prev.txt").string() + " " + (work_dir() / "cur.txt").string();
  CliRun r = run("flow --histograms " + files);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ls = lines(r.out);
  ASSERT_GE(ls.size(), 131u);
  EXPECT_EQ(ls[1], "0 0 0");
  EXPECT_EQ(ls[1 + 64].rfind("64 2", 0), 0u) << ls[1 + 64];
  EXPECT_EQ(ls[1 + 64].back(), '1');
  bool found_flow = false;
  for (const auto& l : ls) {
    if (l.rfind("flow ", 0) == 0) {
      found_flow = true;
      EXPECT_NEAR(std::stod(l.substr(5)), 2.0, 0.1) << l;
    }
  }
  EXPECT_TRUE(found_flow) << r.out;
  // The paper's plain least-squares line: on a clean 2 px shift the same flow.
  const CliRun ols = run("flow --histograms " + files + " --fit ols");
  ASSERT_EQ(ols.code, 0) << ols.err;
  bool ols_flow = false;
  for (const auto& l : lines(ols.out)) {
    if (l.rfind("flow ", 0) != 0) continue;
    ols_flow = true;
    EXPECT_NEAR(std::stod(l.substr(5)), 2.0, 0.1) << l;
  }
  EXPECT_TRUE(ols_flow) << ols.out;
  EXPECT_NE(run("flow --histograms " + files + " --fit median").code, 0);
  r = run("flow --histograms " + files + " --json --half-window 5 --search 4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\"displacement\":[0,", 0), 0u) << r.out.substr(0, 80);
  EXPECT_NE(r.out.find("\"valid\":[false"), std::string::npos);
  const auto fpos = r.out.find("\"flow\":");
  ASSERT_NE(fpos, std::string::npos);
  EXPECT_NEAR(std::stod(r.out.substr(fpos + 7)), 2.0, 0.1);
  EXPECT_NE(r.out.find("\"slope\":"), std::string::npos);
  EXPECT_NE(r.out.find("\"intercept\":"), std::string::npos);
}

TEST(FlowSequence, SyntheticFolderCsv) {
  const fs::path d = make_moving_folder("moving", 12, 2, false);
  const fs::path csv = work_dir() / "moving.csv";
  CliRun r = run("flow " + d.string() + " --csv " + csv.string() + " --height 1.0");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ls = lines(slurp(csv));
  ASSERT_EQ(ls.size(), 13u);  // header + one row per image
  EXPECT_EQ(ls[0], kHeader);
  int checked = 0;
  for (std::size_t i = 2; i < ls.size(); ++i) {
    const auto f = split(ls[i]);
    ASSERT_EQ(f.size(), 13u) << ls[i];
    EXPECT_NEAR(std::stod(f[0]), 0.04 * static_cast<double>(i - 1), 1e-6);
    if (f[1].empty()) continue;
    EXPECT_NEAR(std::stod(f[1]), 2.0, 0.15) << ls[i];
    EXPECT_NEAR(std::stod(f[2]), 0.0, 0.15) << ls[i];
    EXPECT_TRUE(f[5].empty());        // mono: no stereo height
    EXPECT_LT(std::stod(f[6]), 0.0);  // content toward +x -> camera toward -x
    ++checked;
  }
  EXPECT_GE(checked, 9);
  // stdout gets the CSV when no --csv is given; --json gives a summary object.
  r = run("flow " + d.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"frames\":12"), std::string::npos) << r.out.substr(0, 200);
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
}

TEST(FlowSequence, CorruptedFrameCountedAndSkipped) {
  const fs::path d = make_moving_folder("corrupt", 8, 1, true);
  const fs::path csv = work_dir() / "corrupt.csv";
  const CliRun r = run("flow " + d.string() + " --csv " + csv.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("1 corrupted"), std::string::npos) << r.err;
  const auto ls = lines(slurp(csv));
  ASSERT_EQ(ls.size(), 9u);
  const auto f = split(ls[4]);  // img3
  EXPECT_TRUE(f[1].empty());
  EXPECT_EQ(f[12], "");
}

// Side-by-side stereo folder (left camera = right half, like the board) with a known disparity:
// the right camera sees the scene shifted so that left x - right x = kDisparity.
TEST(FlowSequence, CalibrateKnownHeightRecoversOffset) {
  constexpr int kDisparity = 10;
  const fs::path d = work_dir() / "stereo";
  fs::remove_all(d);
  fs::create_directories(d);
  edgeflight::dataset::GrayImage photo;
  std::string err;
  if (!edgeflight::dataset::read_image("/usr/lib/python3/dist-packages/skimage/data/brick.png", photo, err)) {
    GTEST_SKIP() << "no photo: " << err;
  }
  std::ofstream stamps(d / "stamps.txt");
  for (int k = 0; k < 6; ++k) {
    edgeflight::dataset::GrayImage g;
    g.width = 256;
    g.height = 96;
    g.pixels.resize(256 * 96);
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x) {
        const auto row = static_cast<std::size_t>((150 + y) * photo.width);
        g.pixels[static_cast<std::size_t>(y * 256 + 128 + x)] = photo.pixels[row + static_cast<std::size_t>(200 + k + x)];
        g.pixels[static_cast<std::size_t>(y * 256 + x)] = photo.pixels[row + static_cast<std::size_t>(200 + k + kDisparity + x)];
      }
    ASSERT_TRUE(edgeflight::dataset::write_png((d / (std::to_string(k) + ".png")).string(), g, err)) << err;
    stamps << "  " << 0.1 * k << "\n";
  }
  stamps.close();
  // f = 64 / tan(57.4 deg / 2); the height at which B f / h = 8 px leaves an offset of 2 px.
  const double f = 64.0 / std::tan(57.4 * M_PI / 360.0);
  const double h = 0.06 * f / 8.0;
  const CliRun r = run("flow " + d.string() + " --side-by-side left-right --json --calibrate-frames 4 --calibrate-height " +
                       std::to_string(h));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto c = r.out.find("\"calibration\":{\"valid\":true,\"offset_px\":");
  ASSERT_NE(c, std::string::npos) << r.out.substr(0, 400);
  EXPECT_NEAR(std::stod(r.out.substr(c + 40)), 2.0, 0.2);
  const auto hpos = r.out.find("\"height_m\":", r.out.find("\"rows\""));
  ASSERT_NE(hpos, std::string::npos);
  EXPECT_NEAR(std::stod(r.out.substr(hpos + 11)), h, 0.05 * h);
  // Without --side-by-side the folder is mono: no stereo, so calibration is refused.
  const CliRun mono = run("flow " + d.string() + " --calibrate-height 1.0");
  EXPECT_NE(mono.code, 0);
}

TEST(FlowErrors, OneLineAndNonZeroExit) {
  struct Case {
    std::string args, needle;
  };
  const fs::path empty = work_dir() / "empty_dir";
  fs::create_directories(empty);
  const fs::path okdir = make_moving_folder("errs", 4, 1, false);
  std::ofstream(work_dir() / "bad.yaml") << "half_windw: 3\n";
  const std::vector<Case> cases = {
      {"flow /nonexistent/ef_take", "no such directory"},
      {"flow " + empty.string(), "no images"},
      {"flow", "DIR or --histograms"},
      {"flow " + okdir.string() + " --config " + (work_dir() / "bad.yaml").string(), "half_windw"},
      {"flow " + okdir.string() + " --side-by-side diagonal", "--side-by-side"},
      {"flow " + okdir.string() + " --calibrate-height -2", "needs a stereo sequence"},
      {"flow --histograms /nonexistent/a.txt /nonexistent/b.txt", "cannot open"},
      // --no-lk: a build without the OpenCV baseline says so on a line of its own.
      {"eval /nonexistent/take9 --no-lk", "no such directory"},
      {"eval " + okdir.string() + " --no-lk", "stereo"},
  };
  for (const Case& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << " -> " << r.err;
    EXPECT_EQ(lines(r.err).size(), 1u) << c.args << " -> " << r.err;
  }
  const CliRun bad = run("flow " + okdir.string() + " --no-such-option");
  EXPECT_NE(bad.code, 0);
}

TEST(FlowRealData, CsvHasOneRowPerImage) {
  EF_REQUIRE_DATASET("take4");
  const fs::path take = dataset_root() / "take4";
  const fs::path csv = work_dir() / "take4.csv";
  const CliRun r = run("flow " + take.string() + " --csv " + csv.string() + " --calibrate-height optitrack");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ls = lines(slurp(csv));
  ASSERT_EQ(ls.size(), 422u);
  EXPECT_EQ(ls[0], kHeader);
  int heights = 0;
  for (std::size_t i = 1; i < ls.size(); ++i) {
    const auto f = split(ls[i]);
    ASSERT_EQ(f.size(), 13u) << i;
    if (!f[5].empty()) {
      ++heights;
      EXPECT_NEAR(std::stod(f[5]), 1.3, 0.4) << ls[i];  // OptiTrack: ~1.3 m all take
    }
  }
  EXPECT_GT(heights, 400);
  EXPECT_NE(r.err.find("2 repeated"), std::string::npos) << r.err;
}

TEST(EvalRealData, TableAndPlot) {
  EF_REQUIRE_DATASET("take1");
  EF_REQUIRE_DATASET("take3");
  EF_REQUIRE_DATASET("take4");
  const fs::path root = dataset_root();
  const fs::path png = work_dir() / "eval.png";
  const fs::path csv = work_dir() / "eval.csv";
  const CliRun r = run("eval " + (root / "take1").string() + " " + (root / "take3").string() + " " + (root / "take4").string() +
                    " --session take3,take4 --json --plot " + png.string() + " --csv " + csv.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"pooled\":{\"edgeflow\":"), std::string::npos) << r.out;
  edgeflight::dataset::GrayImage img;
  std::string err;
  ASSERT_TRUE(edgeflight::dataset::read_image(png.string(), img, err)) << err;
  EXPECT_GT(img.height, 1000);
  EXPECT_GT(lines(slurp(csv)).size(), 1600u);
  // The filtered rows (the controller's estimator offline) are scored on exactly the raw rows'
  // frames: every frame used has both filtered velocities, and they are not the raw ones.
  EXPECT_NE(r.out.find("\"edgeflow_filtered\":{\"mse_x\":"), std::string::npos) << r.out;
  {
    const auto rows = lines(slurp(csv));
    const auto head = split(rows.at(0));
    const auto col = [&head](const std::string& name) {
      const auto it = std::find(head.begin(), head.end(), name);
      EXPECT_NE(it, head.end()) << name;
      return static_cast<std::size_t>(it - head.begin());
    };
    const std::size_t used = col("used"), ef = col("ef_vx_m_s"), eff = col("ef_filtered_vx_m_s");
    const std::size_t lk = col("lk_valid"), lkf = col("lk_filtered_vx_m_s");
    int n_used = 0, differ = 0;
    for (std::size_t k = 1; k < rows.size(); ++k) {
      const auto f = split(rows[k]);
      ASSERT_EQ(f.size(), head.size()) << rows[k];
      if (f[used] != "1") continue;
      ++n_used;
      ASSERT_FALSE(f[eff].empty()) << rows[k];
      if (f[lk] == "1") ASSERT_FALSE(f[lkf].empty()) << rows[k];
      differ += f[eff] != f[ef];
    }
    EXPECT_GT(n_used, 1500);
    EXPECT_GT(differ, n_used / 2);
  }
  // The target: pooled over takes 1, 3, 4, EdgeFlow (own stereo height) beats LK (OptiTrack
  // height) on MSE and NMXM on both axes. Only checkable with the OpenCV baseline.
  const auto pooled = r.out.substr(r.out.find("\"pooled\""));
  if (pooled.find("\"lk\"") == std::string::npos) GTEST_SKIP() << "built without OpenCV";
  const auto get = [&pooled](const std::string& method, const std::string& key) {
    const auto m = pooled.find("\"" + method + "\":");
    const auto k = pooled.find("\"" + key + "\":", m);
    return std::stod(pooled.substr(k + key.size() + 3));
  };
  EXPECT_LT(get("edgeflow", "mse_x"), get("lk", "mse_x"));
  EXPECT_LT(get("edgeflow", "mse_y"), get("lk", "mse_y"));
  EXPECT_GT(get("edgeflow", "nmxm_x"), get("lk", "nmxm_x"));
  EXPECT_GT(get("edgeflow", "nmxm_y"), get("lk", "nmxm_y"));
}

// A bad take folder is refused with a one-line message and a non-zero exit.
TEST(EvalSimulate, BadTakeFolder) {
  const fs::path empty = work_dir() / "not_a_take";
  fs::create_directories(empty);
  const CliRun r = run("eval --simulate --json " + empty.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("eval"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  const CliRun missing = run("eval --simulate " + (work_dir() / "missing").string());
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("missing"), std::string::npos) << missing.err;
}

// The first 80 frames of take3 (its stamps and the whole OptiTrack log) scored real and simulated.
TEST(EvalSimulateRealData, JsonHasRealAndSimPerAxis) {
  EF_REQUIRE_DATASET("take3");
  const fs::path src = dataset_root() / "take3";
  const fs::path d = work_dir() / "take3_piece";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ifstream tme(src / "%i.bmp.tme");
  std::ofstream out(d / "%i.bmp.tme");
  std::string line;
  for (int k = 1; k <= 80 && std::getline(tme, line); ++k) {
    out << line << '\n';
    fs::copy_file(src / (std::to_string(k) + ".bmp"), d / (std::to_string(k) + ".bmp"));
  }
  out.close();
  fs::copy_file(src / "position.dat", d / "position.dat");
  const fs::path kept = work_dir() / "take3_piece_rendered";
  fs::remove_all(kept);
  const CliRun r = run("eval --simulate --no-lk --json " + d.string() + " --keep-rendered " + kept.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"take\":\"take3_piece\""), std::string::npos) << r.out;
  // --keep-rendered: the rendered take stays, one side-by-side PGM per frame, listed in stamps.txt.
  EXPECT_TRUE(fs::exists(kept / "take3_piece" / "position.dat"));
  std::ifstream stamps(kept / "take3_piece" / "stamps.txt");
  int listed = 0;
  for (std::string name; stamps >> name >> line; ++listed) EXPECT_TRUE(fs::exists(kept / "take3_piece" / name)) << name;
  EXPECT_EQ(listed, 80);
  for (const std::string axis : {"vx", "vy"}) {
    const auto a = r.out.find("\"" + axis + "\":{\"real\":");
    ASSERT_NE(a, std::string::npos) << axis << ": " << r.out;
    for (const std::string side : {"real", "sim"}) {
      const auto s = r.out.find("\"" + side + "\":{", a);
      ASSERT_NE(s, std::string::npos) << axis << " " << side << ": " << r.out;
      for (const std::string key : {"mse", "nmxm", "nmse"}) {
        const auto k = r.out.find("\"" + key + "\":", s);
        ASSERT_NE(k, std::string::npos) << axis << " " << side << " " << key << ": " << r.out;
        const char* text = r.out.c_str() + k + key.size() + 3;
        char* end = nullptr;
        const double v = std::strtod(text, &end);
        EXPECT_NE(end, text) << axis << " " << side << " " << key << " is not a number: " << r.out;  // json null
        EXPECT_TRUE(std::isfinite(v)) << axis << " " << side << " " << key << ": " << r.out;
        if (key != "nmxm") EXPECT_GT(v, 0.0) << axis << " " << side << " " << key;
      }
    }
  }
}

// The calibration protocol: a take of a session is calibrated on its sibling, not on its own
// truth. The sibling here is another take of the same session seen through a board whose right
// camera is moved by 4 px, so its own offset differs from this take's by about 4 px; the session
// protocol must give each take the OTHER's offset.
TEST(EvalProtocolRealData, SessionTakeUsesTheSiblingsOffset) {
  EF_REQUIRE_DATASET("take3");
  EF_REQUIRE_DATASET("take4");
  const fs::path a = make_take_piece("take3", "sessA", 150, 0);
  const fs::path b = make_take_piece("take4", "sessB", 150, 4);
  const std::string both = a.string() + " " + b.string();
  const CliRun own = run("eval " + both + " --no-lk --method edgeflow --json --calibration own");
  ASSERT_EQ(own.code, 0) << own.err;
  const auto a_at = own.out.find("\"take\":\"sessA\""), b_at = own.out.find("\"take\":\"sessB\"");
  const double own_a = json_value(own.out, "disparity_offset_px", a_at);
  const double own_b = json_value(own.out, "disparity_offset_px", b_at);
  ASSERT_GT(std::abs(own_a - own_b), 2.0) << own.out;
  const CliRun ses = run("eval " + both + " --no-lk --method edgeflow --json --session sessA,sessB");
  ASSERT_EQ(ses.code, 0) << ses.err;
  const auto sa = ses.out.find("\"take\":\"sessA\""), sb = ses.out.find("\"take\":\"sessB\"");
  EXPECT_NEAR(json_value(ses.out, "disparity_offset_px", sa), own_b, 1e-9) << ses.out;
  EXPECT_NEAR(json_value(ses.out, "disparity_offset_px", sb), own_a, 1e-9) << ses.out;
  EXPECT_NE(ses.out.find("calibrated on sessB (same session)"), std::string::npos) << ses.out;
  // The sibling is also found beside the take when only this take is evaluated.
  const CliRun alone_dir = run("eval " + a.string() + " --no-lk --method edgeflow --json --session sessA,sessB");
  ASSERT_EQ(alone_dir.code, 0) << alone_dir.err;
  EXPECT_NEAR(json_value(alone_dir.out, "disparity_offset_px"), own_b, 1e-9) << alone_dir.out;
}

// A take alone in its session: calibrated on its first 10 s, scored only after them, and the
// output says so.
TEST(EvalProtocolRealData, TakeAloneIsCalibratedOnItsFirstSeconds) {
  EF_REQUIRE_DATASET("take3");
  const fs::path a = make_take_piece("take3", "aloneA", 150, 0);
  const CliRun own = run("eval " + a.string() + " --no-lk --method edgeflow --json --calibration own");
  ASSERT_EQ(own.code, 0) << own.err;
  const CliRun r = run("eval " + a.string() + " --no-lk --method edgeflow --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("alone in its session: calibrated on its first 10 s, scored on the rest"), std::string::npos) << r.out;
  EXPECT_NE(json_value(r.out, "disparity_offset_px"), json_value(own.out, "disparity_offset_px")) << r.out;
  const double from = json_value(r.out, "scored_from_s");
  ASSERT_TRUE(std::isfinite(from)) << r.out;
  EXPECT_LT(json_value(r.out, "common_frames"), json_value(own.out, "common_frames") - 50) << r.out;
  const CliRun text = run("eval " + a.string() + " --no-lk --method edgeflow");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("scored from t ="), std::string::npos) << text.out;
}

// --method: the paper's row is there by default and differs from EdgeFlow's only through the
// configuration (EdgeFlow run with the paper's configuration gives the paper's figures).
TEST(EvalMethodRealData, PaperRowDiffersFromEdgeFlowOnlyByConfig) {
  EF_REQUIRE_DATASET("take4");
  const fs::path a = make_take_piece("take4", "methodA", 150, 0);
  const CliRun all = run("eval " + a.string() + " --no-lk --json --calibration own");
  ASSERT_EQ(all.code, 0) << all.err;
  const auto pooled = all.out.find("\"pooled\"");
  ASSERT_NE(pooled, std::string::npos) << all.out;
  const auto ef = all.out.find("\"edgeflow\":", pooled), pa = all.out.find("\"paper\":", pooled);
  ASSERT_NE(ef, std::string::npos) << all.out;
  ASSERT_NE(pa, std::string::npos) << all.out;
  EXPECT_NE(json_value(all.out, "mse_x", ef), json_value(all.out, "mse_x", pa)) << all.out;
  const CliRun cfg = run("eval " + a.string() + " --method paper --print-config");
  ASSERT_EQ(cfg.code, 0) << cfg.err;
  EXPECT_NE(cfg.out.find("fit: ols"), std::string::npos) << cfg.out;
  EXPECT_NE(cfg.out.find("refine_iterations: 0"), std::string::npos) << cfg.out;
  const fs::path yaml = work_dir() / "paper.yaml";
  std::ofstream(yaml) << cfg.out;
  const CliRun same = run("eval " + a.string() + " --no-lk --json --calibration own --config " + yaml.string());
  ASSERT_EQ(same.code, 0) << same.err;
  const auto p2 = same.out.find("\"pooled\"");
  for (const std::string key : {"mse_x", "mse_y", "nmxm_x", "nmxm_y"}) {
    EXPECT_EQ(json_value(same.out, key, same.out.find("\"edgeflow\":", p2)), json_value(same.out, key, same.out.find("\"paper\":", p2)))
        << key << ": " << same.out;
  }
  const CliRun only = run("eval " + a.string() + " --no-lk --json --calibration own --method edgeflow");
  ASSERT_EQ(only.code, 0) << only.err;
  EXPECT_EQ(only.out.find("\"paper\":"), std::string::npos) << only.out;
  const CliRun bad = run("eval " + a.string() + " --method lk");
  EXPECT_NE(bad.code, 0);
}
