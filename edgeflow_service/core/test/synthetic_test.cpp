// Accuracy on sequences rendered from real photos with exactly known motion (issue #3 figures).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/edgeflow_test/synthetic.hpp"

namespace edgeflight::edgeflow {
namespace {

using testing::Motion;
using testing::Photo;
using testing::RenderedSequence;

struct Errors {
  double mean_abs_x = 0.0;
  double mean_abs_y = 0.0;
  int used = 0;
  int invalid = 0;
};

const Photo& photo(const std::string& name) {
  static std::vector<std::pair<std::string, Photo>> cache;
  for (auto& [n, p] : cache) {
    if (n == name) return p;
  }
  Photo p;
  std::string err;
  EXPECT_TRUE(testing::load_photo(testing::photo_path(name), p, err)) << err;
  cache.emplace_back(name, std::move(p));
  return cache.back().second;
}

// Runs the core over the sequence and averages |estimate - truth| per axis after a warm-up
// long enough for the horizon to settle (N + 2 frames).
Errors run(const std::string& photo_name, const Motion& m, const Config& cfg, int warmup) {
  RenderedSequence seq;
  std::string err;
  EXPECT_TRUE(testing::render_sequence(photo(photo_name), m, seq, err)) << err;
  EdgeFlow ef(cfg);
  Errors e;
  for (std::size_t t = 0; t < seq.left.size(); ++t) {
    const FlowResult r = ef.update(testing::view(seq.left[t]), ImageView{}, Shift{}, 0.1 * static_cast<double>(t));
    if (static_cast<int>(t) < warmup) continue;
    if (!r.valid) {
      ++e.invalid;
      continue;
    }
    e.mean_abs_x += std::abs(r.flow_x_px - m.vx_px);
    e.mean_abs_y += std::abs(r.flow_y_px - m.vy_px);
    ++e.used;
  }
  if (e.used > 0) {
    e.mean_abs_x /= e.used;
    e.mean_abs_y /= e.used;
  }
  return e;
}

struct Case {
  const char* photo;
  double vx, vy;
  double tol_x, tol_y;
  bool band_compensation = false;  // on at its design value (off by default)
};

class SyntheticFlow : public ::testing::TestWithParam<Case> {};

TEST_P(SyntheticFlow, MeanAbsoluteErrorWithinTolerance) {
  const Case c = GetParam();
  Motion m;
  m.vx_px = c.vx;
  m.vy_px = c.vy;
  const double fastest = std::max(std::abs(c.vx), std::abs(c.vy));
  m.scale = 2.0;
  m.frames = fastest > 4.0 ? 16 : 40;
  // Long enough for the horizon to settle from n = 1 at the slow speeds.
  const int warmup = fastest >= 1.0 ? 3 : Config{}.horizon_max + 2;
  Config cfg;
  if (c.band_compensation) cfg.band_compensation_fraction = Config::kBandCompensationDesignFraction;
  const Errors e = run(c.photo, m, cfg, warmup);
  EXPECT_EQ(e.invalid, 0);
  ASSERT_GE(e.used, 10);
  EXPECT_LE(e.mean_abs_x, c.tol_x) << c.photo << " v=(" << c.vx << "," << c.vy << ")";
  EXPECT_LE(e.mean_abs_y, c.tol_y) << c.photo << " v=(" << c.vx << "," << c.vy << ")";
  std::printf("[ metric ] %s%s v=(%.2f,%.2f) mae_x=%.4f mae_y=%.4f frames=%d\n", c.band_compensation ? "band " : "",
              c.photo, c.vx, c.vy, e.mean_abs_x, e.mean_abs_y, e.used);
}

// 0.05-0.3 px/frame: <= 0.03; 1-8 px/frame: <= 0.1, also with one fast axis: the fast axis <= 0.1,
// the slow axis <= 0.05 with the defaults (the cross-axis limit shortens its horizon) and <= 0.03
// with band compensation, which keeps it long (see README; off by default because it does not
// help on recorded flights).
INSTANTIATE_TEST_SUITE_P(
    Slow, SyntheticFlow,
    ::testing::Values(Case{"gravel.png", 0.05, 0.0, 0.03, 0.03}, Case{"gravel.png", 0.1, -0.1, 0.03, 0.03},
                      Case{"gravel.png", -0.2, 0.15, 0.03, 0.03}, Case{"gravel.png", 0.3, 0.3, 0.03, 0.03},
                      Case{"grass.png", 0.07, -0.05, 0.03, 0.03}, Case{"grass.png", -0.25, 0.12, 0.03, 0.03},
                      Case{"brick.png", 0.12, 0.2, 0.03, 0.03}, Case{"brick.png", -0.3, -0.05, 0.03, 0.03}));

INSTANTIATE_TEST_SUITE_P(
    Fast, SyntheticFlow,
    ::testing::Values(Case{"gravel.png", 1.0, 0.0, 0.1, 0.1}, Case{"gravel.png", -2.5, 1.5, 0.1, 0.1},
                      Case{"gravel.png", 4.3, -3.7, 0.1, 0.1}, Case{"gravel.png", 8.0, 0.0, 0.1, 0.1},
                      Case{"grass.png", -6.2, 7.5, 0.1, 0.1}, Case{"brick.png", 1.4, -5.0, 0.1, 0.1},
                      Case{"grass.png", 0.0, -8.0, 0.1, 0.1}));

INSTANTIATE_TEST_SUITE_P(
    OneFastAxis, SyntheticFlow,
    ::testing::Values(Case{"gravel.png", 6.0, 0.1, 0.1, 0.05}, Case{"gravel.png", 0.08, -5.0, 0.05, 0.1},
                      Case{"grass.png", -3.0, 0.2, 0.1, 0.05}, Case{"brick.png", 0.25, 2.0, 0.05, 0.1},
                      Case{"grass.png", 0.05, 8.0, 0.05, 0.1}, Case{"brick.png", 6.0, 0.1, 0.1, 0.05},
                      Case{"gravel.png", -0.3, 4.0, 0.05, 0.1}, Case{"grass.png", 2.5, -0.15, 0.1, 0.05}));

INSTANTIATE_TEST_SUITE_P(
    OneFastAxisBandCompensation, SyntheticFlow,
    ::testing::Values(Case{"gravel.png", 6.0, 0.1, 0.1, 0.03, true}, Case{"gravel.png", 0.08, -5.0, 0.03, 0.1, true},
                      Case{"grass.png", -3.0, 0.2, 0.1, 0.03, true}, Case{"brick.png", 0.25, 2.0, 0.03, 0.1, true},
                      Case{"grass.png", 0.05, 8.0, 0.03, 0.1, true}, Case{"brick.png", 6.0, 0.1, 0.1, 0.03, true},
                      Case{"gravel.png", -0.3, 4.0, 0.03, 0.1, true}, Case{"grass.png", 2.5, -0.15, 0.1, 0.03, true}));

// The Sobel variant meets the same figures (a few representative cases).
TEST(SyntheticFlowSobel, SameTolerances) {
  Config cfg;
  cfg.gradient = GradientKind::kSobel;
  for (const Case c : {Case{"gravel.png", 0.1, -0.1, 0.03, 0.03}, Case{"grass.png", 0.3, 0.3, 0.03, 0.03},
                       Case{"gravel.png", 4.3, -3.7, 0.1, 0.1}, Case{"brick.png", 6.0, 0.1, 0.1, 0.05}}) {
    Motion m;
    m.vx_px = c.vx;
    m.vy_px = c.vy;
    m.scale = 2.0;
    const double fastest = std::max(std::abs(c.vx), std::abs(c.vy));
    m.frames = fastest > 4.0 ? 16 : 40;
    const Errors e = run(c.photo, m, cfg, fastest >= 1.0 ? 3 : cfg.horizon_max + 2);
    EXPECT_EQ(e.invalid, 0);
    EXPECT_LE(e.mean_abs_x, c.tol_x) << c.photo << " v=(" << c.vx << "," << c.vy << ")";
    EXPECT_LE(e.mean_abs_y, c.tol_y) << c.photo << " v=(" << c.vx << "," << c.vy << ")";
    std::printf("[ metric ] sobel %s v=(%.2f,%.2f) mae_x=%.4f mae_y=%.4f\n", c.photo, c.vx, c.vy, e.mean_abs_x,
                e.mean_abs_y);
  }
}

struct StereoCase {
  const char* photo;
  double disparity_px;
};

class SyntheticStereo : public ::testing::TestWithParam<StereoCase> {};

TEST_P(SyntheticStereo, DisparityWithinFifthOfPixel) {
  const StereoCase c = GetParam();
  Motion m;
  m.frames = 3;
  m.vx_px = 0.3;
  m.stereo_disparity_px = c.disparity_px;
  RenderedSequence seq;
  std::string err;
  ASSERT_TRUE(testing::render_sequence(photo(c.photo), m, seq, err)) << err;
  Config cfg;
  cfg.disparity_offset_px = 0.0;
  EdgeFlow ef(cfg);
  for (std::size_t t = 0; t < seq.left.size(); ++t) {
    const FlowResult r =
        ef.update(testing::view(seq.left[t]), testing::view(seq.right[t]), Shift{}, 0.1 * static_cast<double>(t));
    ASSERT_TRUE(r.height_valid);
    EXPECT_NEAR(r.raw_disparity_px, c.disparity_px, 0.2) << c.photo;
    const double expected_h = cfg.baseline_m * ef.focal_x_px(128) / c.disparity_px;
    EXPECT_NEAR(r.height_m, expected_h, expected_h * 0.2 / c.disparity_px + 1e-6);
    std::printf("[ metric ] %s d=%.2f est=%.3f\n", c.photo, c.disparity_px, r.raw_disparity_px);
  }
}

// One frame whose right image is shifted by another disparity (a wrong match, as near the
// disparity floor on the real board): the raw height jumps, the filtered one does not move, and the frame
// counts as not measured. With the filter off the height is that raw value (the paper's way).
TEST(SyntheticStereoOverTime, OneBadMatchDoesNotMoveTheHeight) {
  Motion m;
  m.frames = 24;
  m.vx_px = 0.3;
  m.stereo_disparity_px = 7.25;
  RenderedSequence seq, other;
  std::string err;
  ASSERT_TRUE(testing::render_sequence(photo("grass.png"), m, seq, err)) << err;
  Motion o = m;
  o.stereo_disparity_px = 23.5;
  ASSERT_TRUE(testing::render_sequence(photo("grass.png"), o, other, err)) << err;
  for (const bool filtered : {true, false}) {
    Config cfg;
    cfg.disparity_offset_px = 0.0;
    cfg.height_filter.enabled = filtered;
    EdgeFlow ef(cfg);
    const double h_true = cfg.baseline_m * ef.focal_x_px(128) / m.stereo_disparity_px;
    constexpr std::size_t kBad = 15;
    for (std::size_t t = 0; t < seq.left.size(); ++t) {
      const auto& right = t == kBad ? other.right[t] : seq.right[t];
      const FlowResult r = ef.update(testing::view(seq.left[t]), testing::view(right), Shift{}, 0.04 * static_cast<double>(t));
      if (t != kBad) {
        ASSERT_TRUE(r.height_valid) << t;
        EXPECT_NEAR(r.height_m, h_true, 0.05 * h_true) << t;
        continue;
      }
      ASSERT_TRUE(std::isfinite(r.raw_height_m));
      EXPECT_GT(std::fabs(r.raw_height_m - h_true), 0.2 * h_true) << "the planted match is not bad";
      if (filtered) {
        EXPECT_FALSE(r.height_measured);
        EXPECT_TRUE(r.height_valid);
        EXPECT_NEAR(r.height_m, h_true, 0.05 * h_true);
        EXPECT_GT(r.height_std_m, 0.f);
      } else {
        EXPECT_FLOAT_EQ(r.height_m, r.raw_height_m);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Pairs, SyntheticStereo,
                         ::testing::Values(StereoCase{"gravel.png", 2.0}, StereoCase{"gravel.png", 5.4},
                                           StereoCase{"grass.png", 7.25}, StereoCase{"brick.png", 12.6},
                                           StereoCase{"grass.png", 23.5}, StereoCase{"gravel.png", 36.8}));

}  // namespace
}  // namespace edgeflight::edgeflow
