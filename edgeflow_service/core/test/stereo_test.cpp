#include "edgeflight/edgeflow/stereo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "edgeflight/edgeflow_test/synthetic.hpp"

namespace edgeflight::edgeflow {
namespace {

double signal(double x) { return 2000.0 + 700.0 * std::sin(0.23 * x) + 400.0 * std::sin(0.71 * x + 0.4) + 150 * std::cos(1.7 * x); }

TEST(Stereo, GlobalMatchFindsTheDisparity) {
  for (const double d : {-3.0, 0.0, 4.0, 6.5, 17.25, 33.0}) {
    std::vector<HistValue> left(128), right(128);
    for (int x = 0; x < 128; ++x) {
      left[static_cast<std::size_t>(x)] = static_cast<HistValue>(std::lround(signal(x)));
      right[static_cast<std::size_t>(x)] = static_cast<HistValue>(std::lround(signal(x + d)));  // x_R = x_L - d
    }
    left[0] = left[127] = right[0] = right[127] = 0;
    const StereoMatch m = match_stereo(left.data(), right.data(), 128, StereoParams{});
    ASSERT_TRUE(m.valid) << d;
    EXPECT_NEAR(m.raw_disparity_px, d, 0.05) << d;
    EXPECT_GT(m.contrast, 0.2f);
  }
}

TEST(Stereo, MinimumAtTheRangeEdgeIsInvalid) {
  // A ramp shifted by 45 px: the cost falls monotonically toward d = 40, the range's edge.
  std::vector<HistValue> left(128), right(128);
  for (int x = 0; x < 128; ++x) {
    left[static_cast<std::size_t>(x)] = 10 * x;
    right[static_cast<std::size_t>(x)] = 10 * (x + 45);
  }
  StereoParams p;  // -8..40
  EXPECT_FALSE(match_stereo(left.data(), right.data(), 128, p).valid);
  const std::vector<HistValue> flat(128, 100);
  EXPECT_FALSE(match_stereo(flat.data(), flat.data(), 128, p).valid);
}

TEST(Stereo, HeightFromDisparity) {
  const double f = focal_length_px(128, 57.4 * M_PI / 180.0);
  EXPECT_NEAR(f, 64.0 / std::tan(0.5 * 57.4 * M_PI / 180.0), 1e-9);
  EXPECT_NEAR(height_from_disparity(5.0, 0.06, f), 0.06 * f / 5.0, 1e-12);
  EXPECT_TRUE(std::isnan(height_from_disparity(0.0, 0.06, f)));
  EXPECT_TRUE(std::isnan(height_from_disparity(-1.0, 0.06, f)));
  EXPECT_TRUE(std::isnan(height_from_disparity(NAN, 0.06, f)));
  EXPECT_TRUE(std::isnan(focal_length_px(0, 1.0)));
}

TEST(Stereo, CalibrationRecoversOffsetRobustly) {
  const double f = focal_length_px(128, 57.4 * M_PI / 180.0);
  const double offset = 2.7;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<double> d, h;
  for (int i = 0; i < 200; ++i) {
    const double height = 0.5 + 0.01 * i;
    h.push_back(height);
    d.push_back(0.06 * f / height + offset + noise(rng));
  }
  for (int i = 0; i < 30; ++i) d[static_cast<std::size_t>(i * 5)] = 35.0;  // gross mismatches
  h[7] = NAN;
  h[8] = -1.0;
  d[9] = NAN;
  const OffsetEstimate est = estimate_disparity_offset(d, h, 0.06, f);
  ASSERT_TRUE(est.valid);
  EXPECT_EQ(est.used, 197);
  EXPECT_NEAR(est.offset_px, offset, 0.05);
  EXPECT_LT(est.mad_px, 0.2);
  EXPECT_FALSE(estimate_disparity_offset(std::vector<double>{}, std::vector<double>{}, 0.06, f).valid);
}

TEST(Stereo, CalibrationFromRenderedFrames) {
  testing::Photo photo;
  std::string err;
  ASSERT_TRUE(testing::load_photo(testing::photo_path("gravel.png"), photo, err)) << err;
  Config cfg;
  const double f = focal_length_px(128, cfg.fov_x_rad);
  const double offset = 3.0;  // an unrectified board's constant disparity error
  std::vector<dataset::GrayImage> lefts, rights;
  std::vector<double> heights;
  for (const double h : {0.8, 1.0, 1.3, 1.6}) {
    testing::Motion m;
    m.frames = 1;
    m.stereo_disparity_px = cfg.baseline_m * f / h + offset;
    testing::RenderedSequence seq;
    ASSERT_TRUE(testing::render_sequence(photo, m, seq, err)) << err;
    lefts.push_back(seq.left[0]);
    rights.push_back(seq.right[0]);
    heights.push_back(h);
  }
  std::vector<ImageView> lv, rv;
  for (std::size_t i = 0; i < lefts.size(); ++i) {
    lv.push_back(testing::view(lefts[i]));
    rv.push_back(testing::view(rights[i]));
  }
  const OffsetEstimate est = estimate_disparity_offset(lv, rv, heights, cfg);
  ASSERT_TRUE(est.valid);
  EXPECT_EQ(est.used, 4);
  EXPECT_NEAR(est.offset_px, offset, 0.2);
}

}  // namespace
}  // namespace edgeflight::edgeflow
