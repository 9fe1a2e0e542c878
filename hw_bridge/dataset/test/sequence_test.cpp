#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "edgeflight/dataset/image_io.hpp"
#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/dataset/stereoboard.hpp"
#include "edgeflight/testsupport/require_dataset.hpp"

namespace fs = std::filesystem;
using namespace edgeflight::dataset;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ef_seq_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

GrayImage filled(int w, int h, int seed) {
  GrayImage g;
  g.width = w;
  g.height = h;
  g.pixels.resize(static_cast<std::size_t>(w * h));
  for (int i = 0; i < w * h; ++i) g.pixels[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>((i * 31 + seed * 17) & 0xFF);
  return g;
}

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

}  // namespace

TEST(NaturalOrder, DigitRunsAsNumbers) {
  EXPECT_TRUE(natural_less("2.bmp", "10.bmp"));
  EXPECT_FALSE(natural_less("10.bmp", "2.bmp"));
  EXPECT_TRUE(natural_less("img_009.png", "img_10.png"));
  EXPECT_TRUE(natural_less("a.png", "b.png"));
  EXPECT_FALSE(natural_less("a.png", "a.png"));
}

TEST(Sequence, StereoBoardLayoutSplitsHalvesAndFlagsRepeats) {
  const fs::path d = fresh_dir("board");
  std::string err;
  // 8x2 side-by-side: left half columns 0..3 = 10, right half columns 4..7 = 200.
  GrayImage sbs;
  sbs.width = 8;
  sbs.height = 2;
  sbs.pixels.assign(16, 10);
  for (int y = 0; y < 2; ++y)
    for (int x = 4; x < 8; ++x) sbs.pixels[static_cast<std::size_t>(y * 8 + x)] = 200;
  // BMP is what the board writes, but the reader sniffs the format, so PGM content works too.
  for (int n = 1; n <= 5; ++n) {
    GrayImage g = sbs;
    if (n != 3) g.pixels[0] = static_cast<std::uint8_t>(n);  // frame 3 differs from 2 only if written differently
    ASSERT_TRUE(write_pgm((d / (std::to_string(n) + ".bmp")).string(), n == 3 ? GrayImage(g) : g, err)) << err;
  }
  // Make 3 a byte copy of 2.
  fs::copy_file(d / "2.bmp", d / "3.bmp", fs::copy_options::overwrite_existing);
  write_text(d / "%i.bmp.tme", "1.0\n1.1\n1.1\n1.3\n1.31\n9.9\n");  // extra stamp without image is ignored
  Sequence seq;
  ASSERT_TRUE(open_sequence(d.string(), {}, seq, err)) << err;
  EXPECT_EQ(seq.layout, Layout::kStereoBoard);
  ASSERT_EQ(seq.frames.size(), 5u);
  // Positive steps 0.1, 0.2, 0.01 -> median 0.1; 0.01 < 0.5 * 0.1 is a burst.
  EXPECT_NEAR(seq.median_interval_s, 0.1, 1e-9);
  EXPECT_TRUE(seq.frames[4].interval_too_short);
  EXPECT_FALSE(seq.frames[3].interval_too_short);
  EXPECT_EQ(seq.short_intervals, 1);
  EXPECT_EQ(seq.frames[1].name, "2.bmp");
  EXPECT_DOUBLE_EQ(seq.frames[3].stamp_s, 1.3);
  EXPECT_TRUE(seq.frames[2].repeated_image);
  EXPECT_TRUE(seq.frames[2].stamp_not_increasing);
  EXPECT_EQ(seq.repeated_images, 1);
  EXPECT_EQ(seq.non_increasing_stamps, 1);
  StereoFrame f;
  ASSERT_TRUE(load_frame(seq, 0, f, err)) << err;
  ASSERT_EQ(f.left.width, 4);
  ASSERT_EQ(f.right.width, 4);
  EXPECT_EQ(f.left.pixels[0], 200);   // LEFT camera = RIGHT half
  EXPECT_EQ(f.right.pixels[1], 10);
  EXPECT_EQ(f.right.pixels[0], 1);
  EXPECT_FALSE(load_frame(seq, 0, f, err, 128, 96));
  EXPECT_NE(err.find("differs"), std::string::npos);
}

TEST(Sequence, GenericFolderStampForms) {
  const fs::path d = fresh_dir("generic");
  std::string err;
  for (int n : {1, 2, 10}) ASSERT_TRUE(write_png((d / ("f" + std::to_string(n) + ".png")).string(), filled(6, 4, n), err));
  write_text(d / "stamps.txt", "# t [s]\n0.5\n0.6\n\n0.7\n");
  Sequence seq;
  ASSERT_TRUE(open_sequence(d.string(), {}, seq, err)) << err;
  EXPECT_EQ(seq.layout, Layout::kGenericFolder);
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.frames[2].name, "f10.png");  // natural order, not lexicographic
  EXPECT_DOUBLE_EQ(seq.frames[2].stamp_s, 0.7);
  StereoFrame f;
  ASSERT_TRUE(load_frame(seq, 1, f, err)) << err;
  EXPECT_EQ(f.left.width, 6);
  EXPECT_EQ(f.right.width, 0);  // mono

  write_text(d / "pairs.txt", "f10.png 3.0\nf1.png 1.0\n");
  SequenceOptions opt;
  opt.stamps_file = "pairs.txt";
  opt.side_by_side = SideBySide::kLeftIsLeftHalf;
  ASSERT_TRUE(open_sequence(d.string(), opt, seq, err)) << err;
  ASSERT_EQ(seq.frames.size(), 2u);
  EXPECT_EQ(seq.frames[0].name, "f10.png");
  EXPECT_TRUE(seq.frames[1].stamp_not_increasing);
  ASSERT_TRUE(load_frame(seq, 0, f, err)) << err;
  EXPECT_EQ(f.left.width, 3);
  EXPECT_EQ(f.right.width, 3);
  const GrayImage src = filled(6, 4, 10);
  EXPECT_EQ(f.left.pixels[0], src.pixels[0]);
  EXPECT_EQ(f.right.pixels[0], src.pixels[3]);
}

TEST(Sequence, ErrorsNameTheProblem) {
  Sequence seq;
  std::string err;
  EXPECT_FALSE(open_sequence("/nonexistent/ef_dir", {}, seq, err));
  EXPECT_NE(err.find("no such directory"), std::string::npos) << err;
  const fs::path empty = fresh_dir("empty");
  EXPECT_FALSE(open_sequence(empty.string(), {}, seq, err));
  EXPECT_NE(err.find("no images"), std::string::npos) << err;
  const fs::path d = fresh_dir("bad");
  ASSERT_TRUE(write_pgm((d / "a.pgm").string(), filled(4, 4, 1), err));
  EXPECT_FALSE(open_sequence(d.string(), {}, seq, err));
  EXPECT_NE(err.find("no stamps file"), std::string::npos) << err;
  write_text(d / "stamps.txt", "0.1\n0.2\n");
  EXPECT_FALSE(open_sequence(d.string(), {}, seq, err));
  EXPECT_NE(err.find("2 stamps"), std::string::npos) << err;
  write_text(d / "stamps.txt", "zero\n");
  EXPECT_FALSE(open_sequence(d.string(), {}, seq, err));
  EXPECT_NE(err.find("stamps.txt:1"), std::string::npos) << err;
  write_text(d / "stamps.txt", "b.pgm 0.1\n");
  EXPECT_FALSE(open_sequence(d.string(), {}, seq, err));
  EXPECT_NE(err.find("b.pgm not found"), std::string::npos) << err;
  // Corrupt image: listed fine, load fails with a message.
  write_text(d / "stamps.txt", "0.1\n");
  write_text(d / "a.pgm", "P5\n4 4\n255\nxx");
  ASSERT_TRUE(open_sequence(d.string(), {}, seq, err)) << err;
  StereoFrame f;
  EXPECT_FALSE(load_frame(seq, 0, f, err));
  EXPECT_NE(err.find("a.pgm"), std::string::npos) << err;
  EXPECT_FALSE(load_frame(seq, 5, f, err));
}

// --- OptiTrack ----------------------------------------------------------------------------------

namespace {
std::string row(double t, double x, double y, double z, double roll = 0, double pitch = 0, double yaw = 0) {
  std::ostringstream s;
  s.precision(9);
  s << t << '\t' << 1000 << '\t' << x << '\t' << y << '\t' << z << '\t' << roll << '\t' << pitch << '\t' << yaw << '\n';
  return s.str();
}
}  // namespace

TEST(OptiTrack, CleansNoTrackingRepeatsAndFrozenStretches) {
  std::string text;
  text += "20.0\t-431602080\t-431602080\t-431602080\t-431602080\t135\t0\t135\n";
  text += "garbage line\n";
  // 0.05 s updates moving +1 m/s along X, each pose logged twice (the logger's repeat).
  for (int k = 0; k <= 20; ++k) {
    const double t = 21.0 + 0.05 * k;
    text += row(t, 1.0 * 0.05 * k, 1.2, 0.0);
    text += row(t + 0.015, 1.0 * 0.05 * k, 1.2, 0.0);
  }
  text += row(22.015, 5, 5, 5);  // repeated log stamp (22.015 already logged): dropped
  // Frozen: last pose repeated for 1 s (tracking lost), then tracking resumes elsewhere.
  for (int k = 1; k <= 20; ++k) text += row(22.015 + 0.05 * k, 1.0, 1.2, 0.0);
  for (int k = 0; k <= 10; ++k) text += row(23.1 + 0.05 * k, 2.0, 1.2, -1.0 * 0.05 * k);
  std::istringstream in(text);
  OptiTrackTrack track;
  std::string err;
  ASSERT_TRUE(parse_optitrack(in, {}, track, err)) << err;
  const OptiTrackStats& st = track.stats();
  EXPECT_EQ(st.no_tracking_rows, 1);
  EXPECT_EQ(st.malformed_rows, 1);
  EXPECT_EQ(st.repeated_stamp_rows, 1);
  EXPECT_EQ(st.repeated_pose_rows, 21 + 20);
  EXPECT_EQ(st.gaps, 1);
  EXPECT_EQ(track.samples().size(), 21u + 11u);

  Vec3d p, v;
  ASSERT_TRUE(track.position_at(21.525, p));
  EXPECT_NEAR(p.x, 0.525, 1e-9);
  EXPECT_NEAR(p.y, 1.2, 1e-12);
  EXPECT_FALSE(track.position_at(22.5, p));   // inside the frozen stretch
  EXPECT_FALSE(track.position_at(20.5, p));   // before tracking
  EXPECT_FALSE(track.position_at(30.0, p));   // after the log
  ASSERT_TRUE(track.velocity_at(21.5, 0.1, v));
  EXPECT_NEAR(v.x, 1.0, 1e-9);
  EXPECT_NEAR(v.z, 0.0, 1e-12);
  EXPECT_FALSE(track.velocity_at(21.95, 0.1, v));  // window reaches into the gap
  ASSERT_TRUE(track.velocity_at(23.3, 0.1, v));
  EXPECT_NEAR(v.z, -1.0, 1e-9);
  EXPECT_FALSE(track.mean_velocity(21.5, 23.3, v));  // across the gap
  ASSERT_TRUE(track.mean_velocity(21.1, 21.6, v));
  EXPECT_NEAR(v.x, 1.0, 1e-9);
}

TEST(OptiTrack, YawUnwrapsAndGivesRates) {
  std::string text;
  // Yaw turning at +90 deg/s through +180 -> -180; roll and pitch constant 0.
  for (int k = 0; k <= 40; ++k) {
    double yaw = 170.0 + 90.0 * 0.025 * k;
    if (yaw > 180.0) yaw -= 360.0;
    text += row(1.0 + 0.025 * k, 0.001 * k, 1.0, 0.0, 0.0, 0.0, yaw);
  }
  std::istringstream in(text);
  OptiTrackTrack track;
  std::string err;
  ASSERT_TRUE(parse_optitrack(in, {}, track, err)) << err;
  Vec3d e, w;
  ASSERT_TRUE(track.euler_rates_at(1.5, 0.1, e));
  EXPECT_NEAR(e.z, 90.0 * 3.14159265358979 / 180.0, 1e-6);
  ASSERT_TRUE(track.body_rates_at(1.5, 0.1, w));
  EXPECT_NEAR(w.x, 0.0, 1e-9);
  EXPECT_NEAR(w.z, e.z, 1e-9);  // level: body yaw rate == yaw rate
}

TEST(OptiTrack, ConfigValidationNamesKey) {
  OptiTrackConfig c;
  c.max_gap_s = -1;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_gap_s"), std::string::npos);
  }
  std::istringstream in("nothing useful\n");
  OptiTrackTrack t;
  std::string err;
  EXPECT_FALSE(parse_optitrack(in, {}, t, err));
  EXPECT_FALSE(read_optitrack("/nonexistent/position.dat", {}, t, err));
}

TEST(AxisMapping, RecoversRotationAndReflection) {
  std::vector<std::array<double, 2>> ref, est_rot, est_refl;
  const double a = 0.7;
  for (int k = 0; k < 50; ++k) {
    const double u = std::sin(0.3 * k), w = std::cos(0.17 * k) * 0.5;
    ref.push_back({u, w});
    est_rot.push_back({std::cos(a) * u - std::sin(a) * w, std::sin(a) * u + std::cos(a) * w});
    // Reflection: image = [[0, 1], [1, 0]] * ref (axes swapped), scaled by 0.8 (scale does not matter).
    est_refl.push_back({0.8 * w, 0.8 * u});
  }
  AxisMapping m = fit_axis_mapping(est_rot, ref);
  EXPECT_FALSE(m.reflected);
  EXPECT_NEAR(m.angle_rad, a, 1e-9);
  EXPECT_NEAR(m.residual_rms, 0.0, 1e-9);
  m = fit_axis_mapping(est_refl, ref);
  EXPECT_TRUE(m.reflected);
  EXPECT_NEAR(m.m[0][0], 0.0, 1e-9);
  EXPECT_NEAR(m.m[0][1], 1.0, 1e-9);
  EXPECT_NEAR(m.m[1][0], 1.0, 1e-9);
  EXPECT_NEAR(m.m[1][1], 0.0, 1e-9);
  EXPECT_EQ(fit_axis_mapping({}, {}).samples, 0);
}

TEST(RealData, TakesOpenWithExpectedCounts) {
  EF_REQUIRE_DATASET("");
  const fs::path root = edgeflight::testsupport::dataset_dir();
  struct Expect {
    const char* take;
    std::size_t frames;
  };
  for (const Expect e : {Expect{"take1", 873}, Expect{"take3", 341}, Expect{"take4", 421}}) {
    Sequence seq;
    std::string err;
    ASSERT_TRUE(open_sequence((root / e.take).string(), {}, seq, err)) << err;
    EXPECT_EQ(seq.layout, Layout::kStereoBoard);
    EXPECT_EQ(seq.frames.size(), e.frames) << e.take;
    EXPECT_GE(seq.repeated_images, 1) << e.take;  // the README: a few images repeat byte for byte
    EXPECT_FALSE(seq.optitrack_path.empty());
    StereoFrame f;
    ASSERT_TRUE(load_frame(seq, 0, f, err, 128, 96)) << err;
    OptiTrackTrack track;
    ASSERT_TRUE(read_optitrack(seq.optitrack_path, {}, track, err)) << err;
    EXPECT_GE(track.stats().no_tracking_rows, 1) << e.take;
    // Ground truth exists at most image stamps and every value there is finite.
    int valid = 0;
    for (const FrameEntry& fr : seq.frames) {
      Vec3d p;
      if (track.position_at(fr.stamp_s, p)) {
        ++valid;
        EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
        EXPECT_GT(p.y, -0.1);  // Y is height above the floor
      }
    }
    EXPECT_GT(valid, static_cast<int>(seq.frames.size()) * 8 / 10) << e.take;
  }
  // take1 ends with seconds of frozen pose (tracking lost): no ground truth there.
  OptiTrackTrack t1;
  std::string err;
  ASSERT_TRUE(read_optitrack((root / "take1" / "position.dat").string(), {}, t1, err));
  EXPECT_GE(t1.stats().gaps, 1);
  Vec3d p;
  EXPECT_FALSE(t1.position_at(133.0, p));
  EXPECT_TRUE(t1.position_at(60.0, p));
  // Derived body rates and velocities for the player: finite and physically plausible for a
  // hand-carried board (|w| well below 20 rad/s, |v| below 5 m/s) wherever they exist.
  int rates = 0;
  for (double t = 21.0; t < 128.0; t += 0.1) {
    Vec3d w, v;
    if (t1.body_rates_at(t, 0.05, w)) {
      ++rates;
      EXPECT_LT(std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z), 20.0) << t;
    }
    if (t1.velocity_at(t, 0.1, v)) {
      EXPECT_LT(std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z), 5.0) << t;
    }
  }
  EXPECT_GT(rates, 900);
}
