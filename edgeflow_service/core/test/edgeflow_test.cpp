#include "edgeflight/edgeflow/edgeflow.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "edgeflight/edgeflow_test/synthetic.hpp"

namespace edgeflight::edgeflow {
namespace {

using testing::Motion;
using testing::RenderedSequence;

const testing::Photo& gravel() {
  static const testing::Photo p = [] {
    testing::Photo out;
    std::string err;
    if (!testing::load_photo(testing::photo_path("gravel.png"), out, err)) ADD_FAILURE() << err;
    return out;
  }();
  return p;
}

RenderedSequence render(Motion m) {
  RenderedSequence seq;
  std::string err;
  EXPECT_TRUE(testing::render_sequence(gravel(), m, seq, err)) << err;
  return seq;
}

// The last result of `flow` over the left images of `seq` at 10 Hz, frame i given shift(i).
template <typename ShiftOf>
FlowResult last_result(EdgeFlow& flow, const RenderedSequence& seq, const ShiftOf& shift) {
  FlowResult r;
  for (std::size_t i = 0; i < seq.left.size(); ++i) {
    r = flow.update(testing::view(seq.left[i]), ImageView{}, shift(i), 0.1 * static_cast<double>(i));
  }
  return r;
}
FlowResult last_result(EdgeFlow& flow, const RenderedSequence& seq) {
  return last_result(flow, seq, [](std::size_t) { return Shift{}; });
}

TEST(Config, ValidateNamesTheKeyAndRange) {
  EXPECT_NO_THROW(Config{}.validate());
  Config c;
  c.half_window = 0;
  try {
    c.validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "half_window: value 0 outside allowed range [1, 64]");
  }
  c = Config{};
  c.max_width = 20;  // too small for W = 9, D = 10
  EXPECT_THROW(EdgeFlow{c}, std::invalid_argument);
  c = Config{};
  c.fov_x_rad = NAN;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = Config{};
  c.disparity_min_px = 10;
  c.disparity_max_px = 5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = Config{};
  c.max_width = 1000;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(EdgeFlow, StateFitsSixteenKibAtReferenceSize) {
  const EdgeFlow ef(Config{});
  EXPECT_LE(ef.state_bytes(), 16u * 1024u);
  EXPECT_GT(ef.state_bytes(), 11u * (128 + 96) * 2u);  // at least the uint16 ring itself
}

TEST(EdgeFlow, RejectsBadInputWithoutCrashing) {
  Motion m;
  m.frames = 4;
  m.vx_px = 0.5;
  const RenderedSequence seq = render(m);
  EdgeFlow ef(Config{});
  const ImageView none{};
  EXPECT_EQ(ef.update(none, none, Shift{}, 0.0).status, Status::kNullImage);
  ImageView v = testing::view(seq.left[0]);
  FlowResult r = ef.update(v, none, Shift{}, 0.0);
  EXPECT_EQ(r.status, Status::kFirstFrame);
  EXPECT_FALSE(r.valid);
  EXPECT_FALSE(r.height_valid);  // mono
  EXPECT_TRUE(std::isnan(r.height_m));

  ImageView bad = v;
  bad.stride = 10;
  EXPECT_EQ(ef.update(bad, none, Shift{}, 1.0).status, Status::kBadSize);
  bad = v;
  bad.width = 200;  // above max_width
  bad.stride = 200;
  EXPECT_EQ(ef.update(bad, none, Shift{}, 1.0).status, Status::kBadSize);
  bad = v;
  bad.height = 0;
  EXPECT_EQ(ef.update(bad, none, Shift{}, 1.0).status, Status::kBadSize);
  ImageView right_bad = testing::view(seq.left[1]);
  right_bad.width = 100;
  EXPECT_EQ(ef.update(testing::view(seq.left[1]), right_bad, Shift{}, 1.0).status, Status::kBadSize);

  EXPECT_EQ(ef.update(testing::view(seq.left[1]), none, Shift{}, NAN).status, Status::kBadStamp);
  EXPECT_EQ(ef.update(testing::view(seq.left[1]), none, Shift{}, 0.0).status, Status::kBadStamp);  // not increasing
  EXPECT_EQ(ef.update(testing::view(seq.left[1]), none, Shift{}, -1.0).status, Status::kBadStamp);
  // Rejected frames left the state alone: the next good frame compares with frame 0.
  r = ef.update(testing::view(seq.left[1]), none, Shift{}, 0.1);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.flow_x_px, 0.5, 0.1);
  EXPECT_NEAR(r.dt_s, 0.1, 1e-12);

  // Non-finite rotation is ignored rather than propagated.
  r = ef.update(testing::view(seq.left[2]), none, Shift{NAN, INFINITY}, 0.2);
  EXPECT_TRUE(r.valid);
  EXPECT_TRUE(std::isfinite(r.flow_x_px));

  // A size change resets and reports.
  std::vector<std::uint8_t> small(100 * 80, 128);
  r = ef.update(ImageView{small.data(), 100, 80, 100}, none, Shift{}, 0.3);
  EXPECT_EQ(r.status, Status::kSizeChanged);
  EXPECT_FALSE(r.valid);
  // Texture-less frames: no flow rather than a made-up zero.
  r = ef.update(ImageView{small.data(), 100, 80, 100}, none, Shift{}, 0.4);
  EXPECT_EQ(r.status, Status::kNoFlow);
  EXPECT_FALSE(r.flow_x_valid);
  EXPECT_EQ(r.quality_x, 0.f);
}

TEST(EdgeFlow, HorizonGrowsForSlowMotionAndTimingFollowsIt) {
  Motion m;
  m.frames = 16;
  m.vx_px = 0.12;
  m.vy_px = -0.3;
  const RenderedSequence seq = render(m);
  EdgeFlow ef(Config{});
  FlowResult r;
  std::vector<double> t;
  double now = 0.0;
  for (std::size_t i = 0; i < seq.left.size(); ++i) {
    now += (i % 2 == 0) ? 0.1 : 0.2;  // irregular frame intervals
    t.push_back(now);
    r = ef.update(testing::view(seq.left[i]), ImageView{}, Shift{}, now);
  }
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.horizon_x, 9);  // ceil(1 / 0.12)
  EXPECT_EQ(r.horizon_y, 4);  // ceil(1 / 0.3)
  const std::size_t last = t.size() - 1;
  EXPECT_NEAR(r.dt_x_s, (t[last] - t[last - 9]) / 9, 1e-9);
  EXPECT_NEAR(r.dt_y_s, (t[last] - t[last - 4]) / 4, 1e-9);
  EXPECT_NEAR(r.dt_s, r.dt_x_s, 1e-12);  // the longer horizon
  EXPECT_NEAR(r.flow_x_px, 0.12, 0.03);
  EXPECT_NEAR(r.flow_y_px, -0.3, 0.03);
  EXPECT_GT(r.quality_x, 0.f);
  EXPECT_LE(r.quality_x, 1.f);
}

TEST(EdgeFlow, FastAxisLimitsTheOtherAxisHorizon) {
  Motion m;
  m.frames = 14;
  m.vx_px = 0.05;
  m.vy_px = 4.0;
  const RenderedSequence seq = render(m);
  Config no_band;
  no_band.band_compensation_fraction = 0.f;  // cross-axis limit alone
  Config band = no_band;
  band.band_compensation_fraction = Config::kBandCompensationDesignFraction;
  EdgeFlow limited(no_band);
  EdgeFlow banded(band);
  const FlowResult a = last_result(limited, seq);
  const FlowResult b = last_result(banded, seq);
  ASSERT_TRUE(a.valid);
  EXPECT_EQ(a.horizon_y, 1);
  EXPECT_EQ(a.horizon_x, 1);  // floor(0.05 * 96 / 4) = 1; alone it would be 10
  EXPECT_NEAR(a.flow_y_px, 4.0, 0.1);
  EXPECT_NEAR(a.flow_x_px, 0.05, 0.05);
  // Band compensation: the slow axis keeps a long horizon over the common rows
  // (band depth <= 0.25 * 96 = 24 rows, i.e. up to 5 frames at 4 px/frame).
  ASSERT_TRUE(b.valid);
  EXPECT_EQ(b.horizon_y, 1);
  EXPECT_GE(b.horizon_x, 2);
  EXPECT_LE(b.horizon_x, 5);
  EXPECT_NEAR(b.flow_y_px, 4.0, 0.1);
  EXPECT_NEAR(b.flow_x_px, 0.05, 0.02);
}

TEST(EdgeFlow, RotationOffsetLetsShiftsBeyondTheSearchBeFound) {
  // 13 px/frame of content motion, all of it "rotation": outside D = 10 without the offset.
  Motion m;
  m.frames = 5;
  m.vx_px = 13.0;
  m.scale = 1.0;
  const RenderedSequence seq = render(m);
  EdgeFlow with(Config{});
  EdgeFlow without(Config{});
  const FlowResult a = last_result(with, seq, [](std::size_t i) { return Shift{i == 0 ? 0.f : 13.f, 0.f}; });
  const FlowResult b = last_result(without, seq);
  ASSERT_TRUE(a.flow_x_valid);
  EXPECT_NEAR(a.flow_x_px, 13.0, 0.1);  // includes the rotation part
  EXPECT_FLOAT_EQ(a.search_offset_x_px, 13.f);
  EXPECT_FALSE(b.flow_x_valid && std::abs(b.flow_x_px - 13.0) < 0.5);
}

TEST(EdgeFlow, StereoHeightAndOffset) {
  Config cfg;
  EdgeFlow probe(cfg);
  const double f = probe.focal_x_px(128);
  Motion m;
  m.frames = 2;
  m.stereo_disparity_px = 0.06 * f / 1.3 + 2.0;  // 1.3 m with a 2 px board offset
  const RenderedSequence seq = render(m);
  cfg.disparity_offset_px = 2.0;
  EdgeFlow ef(cfg);
  FlowResult r = ef.update(testing::view(seq.left[0]), testing::view(seq.right[0]), Shift{}, 0.0);
  ASSERT_TRUE(r.height_valid);  // first frame already has a height
  EXPECT_NEAR(r.height_m, 1.3, 0.05);
  EXPECT_NEAR(r.raw_disparity_px - r.disparity_px, 2.0, 1e-5);
  EXPECT_GT(r.quality_stereo, 0.f);
  // Offset larger than the measured disparity: invalid, NaN, quality 0.
  cfg.disparity_offset_px = 20.0;
  EdgeFlow wrong(cfg);
  r = wrong.update(testing::view(seq.left[0]), testing::view(seq.right[0]), Shift{}, 0.0);
  EXPECT_FALSE(r.height_valid);
  EXPECT_TRUE(std::isnan(r.height_m));
  EXPECT_EQ(r.quality_stereo, 0.f);
}

TEST(EdgeFlow, LargestFrameSizeAndSobel) {
  // 640x480 crops of a smoothed random texture moved by whole pixels (exact shifts).
  const int big_w = 700, big_h = 520;
  std::vector<float> tex(static_cast<std::size_t>(big_w * big_h));
  unsigned seed = 12345;
  for (auto& v : tex) {
    seed = seed * 1664525u + 1013904223u;
    v = static_cast<float>(seed >> 24);
  }
  std::vector<std::uint8_t> img(static_cast<std::size_t>(big_w * big_h));
  for (int y = 1; y < big_h - 1; ++y) {
    for (int x = 1; x < big_w - 1; ++x) {
      float acc = 0.f;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) acc += tex[static_cast<std::size_t>((y + dy) * big_w + x + dx)];
      }
      img[static_cast<std::size_t>(y * big_w + x)] = static_cast<std::uint8_t>(acc / 9.f);
    }
  }
  for (const GradientKind kind : {GradientKind::kCentralDifference, GradientKind::kSobel}) {
    Config cfg;
    cfg.max_width = 640;
    cfg.max_height = 480;
    cfg.gradient = kind;
    EdgeFlow ef(cfg);
    FlowResult r;
    for (int t = 0; t < 6; ++t) {
      // Content moves +2 px/frame in x and -1 px/frame in y: the window moves the other way.
      const int x0 = 40 - 2 * t;
      const int y0 = 10 + t;
      r = ef.update(ImageView{img.data() + y0 * big_w + x0, 640, 480, big_w}, ImageView{}, Shift{}, 0.05 * t);
    }
    ASSERT_TRUE(r.valid) << to_string(r.status);
    EXPECT_NEAR(r.flow_x_px, 2.0, 0.05);
    EXPECT_NEAR(r.flow_y_px, -1.0, 0.05);
  }
}


TEST(Status, Names) {
  EXPECT_STREQ(to_string(Status::kOk), "ok");
  EXPECT_STREQ(to_string(Status::kBadStamp), "bad_stamp");
}

}  // namespace
}  // namespace edgeflight::edgeflow
