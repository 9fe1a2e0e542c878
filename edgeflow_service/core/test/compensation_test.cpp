#include "edgeflight/edgeflow/compensation.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "edgeflight/edgeflow/histogram.hpp"

namespace edgeflight::edgeflow {
namespace {

constexpr int kW = 128;
constexpr int kH = 96;

// A tall random texture; a frame is kH rows of it starting at `top` (content moved +S rows
// between two frames = the later frame starts S rows higher).
struct Scene {
  std::vector<std::uint8_t> px;
  Scene() : px(static_cast<std::size_t>(kW) * 3 * kH) {
    std::uint32_t s = 12345u;
    for (auto& p : px) {
      s = s * 1664525u + 1013904223u;
      p = static_cast<std::uint8_t>(s >> 24);
    }
  }
  ImageView frame(int top) const { return ImageView{px.data() + static_cast<std::size_t>(top) * kW, kW, kH, kW}; }
};

std::vector<HistValue> hist_x(const ImageView& img) {
  std::vector<HistValue> h(kW);
  edge_histogram_x(img, GradientKind::kCentralDifference, h.data());
  return h;
}

// Content moved +2 rows: the previous frame's last 2 rows left, the current frame's first 2
// entered. After strip compensation the two x histograms sum the same scene rows: equal exactly.
TEST(StripCompensation, IntegerShiftMakesHistogramsEqual) {
  const Scene scene;
  const ImageView prev_img = scene.frame(40);
  const ImageView cur_img = scene.frame(38);
  StripCompensation strips;
  strips.allocate(Axis::kX, 6, kW, 0);
  strips.next_frame();
  strips.compute(prev_img, GradientKind::kCentralDifference, 3);
  strips.next_frame();
  EXPECT_FALSE(strips.computed());
  strips.compute(cur_img, GradientKind::kCentralDifference, 3);
  EXPECT_TRUE(strips.computed());
  std::vector<HistValue> prev = hist_x(prev_img);
  std::vector<HistValue> cur = hist_x(cur_img);
  ASSERT_NE(prev, cur);
  strips.apply(2.f, 0.5f, kW, prev.data(), cur.data());
  EXPECT_EQ(prev, cur);
}

TEST(StripCompensation, BelowThresholdOrWithoutStripsChangesNothing) {
  const Scene scene;
  StripCompensation strips;
  strips.allocate(Axis::kX, 6, kW, 0);
  strips.next_frame();
  strips.compute(scene.frame(40), GradientKind::kCentralDifference, 3);
  strips.next_frame();  // current frame without strips
  std::vector<HistValue> prev = hist_x(scene.frame(40));
  std::vector<HistValue> cur = hist_x(scene.frame(38));
  const std::vector<HistValue> prev0 = prev, cur0 = cur;
  strips.apply(2.f, 0.5f, kW, prev.data(), cur.data());
  EXPECT_EQ(prev, prev0);
  EXPECT_EQ(cur, cur0);
  strips.compute(scene.frame(38), GradientKind::kCentralDifference, 3);
  strips.apply(0.4f, 0.5f, kW, prev.data(), cur.data());  // |S| below cross_compensation_min_px
  EXPECT_EQ(prev, prev0);
  EXPECT_EQ(cur, cur0);
}

TEST(StripCompensation, DepthFollowsTheOtherAxisAndYieldsToBands) {
  StripCompensation strips;
  strips.allocate(Axis::kX, 6, kW, 0);
  Config c;  // cross_compensation_min_px 0.5, band_compensation_min_px 1.5
  c.band_compensation_fraction = Config::kBandCompensationDesignFraction;
  EXPECT_EQ(strips.depth_for(AxisMotion{false, 1.f}, c), 0);
  EXPECT_EQ(strips.depth_for(AxisMotion{true, 0.2f}, c), 0);
  EXPECT_EQ(strips.depth_for(AxisMotion{true, 1.f}, c), 3);    // ceil(1.5) + 1
  EXPECT_EQ(strips.depth_for(AxisMotion{true, -1.f}, c), 3);
  EXPECT_EQ(strips.depth_for(AxisMotion{true, 2.f}, c), 0);    // >= 1.25 * 1.5: bands cover it
  Config no_band;
  no_band.band_compensation_fraction = 0.f;
  EXPECT_EQ(strips.depth_for(AxisMotion{true, 8.f}, no_band), 6);  // capped at depth_max
}

// A slow x axis (0.1 px/frame) next to y moving +2 px/frame keeps a band of the rows that will
// leave the view; three frames later (S = 2 + 2 + 1 = 5 rows) the band horizon is 3 and the
// compensated histograms sum the same scene rows: equal exactly for an integer S.
TEST(BandCompensation, HorizonAndIntegerShiftMakeHistogramsEqual) {
  const Scene scene;
  Config c;
  c.band_compensation_fraction = Config::kBandCompensationDesignFraction;
  BandCompensation band;
  band.allocate(Axis::kX, 4, kW, 0);
  band.reset();
  std::vector<HistValue> tmp(kW);
  const ImageView prev_img = scene.frame(60);
  band.store(0, prev_img, c, AxisMotion{true, 0.1f}, AxisMotion{true, 2.f}, kW, kH, tmp.data());
  for (int slot = 1; slot <= 3; ++slot) {  // later frames: no valid x flow, so no band of their own
    band.store(slot, scene.frame(60 - 2 * slot), c, AxisMotion{false, 0.f}, AxisMotion{true, 2.f}, kW, kH,
               tmp.data());
  }
  const float other_flow[4] = {2.f, 2.f, 2.f, 0.f};
  float total = 0.f;
  const int n = band.horizon(c, AxisMotion{true, 0.1f}, 1.f, other_flow, RingIndex{4, 3}, 3, total);
  EXPECT_EQ(n, 3);
  EXPECT_FLOAT_EQ(total, 5.f);

  const ImageView cur_img = scene.frame(55);
  std::vector<HistValue> prev = hist_x(prev_img);
  const std::vector<HistValue> full = hist_x(cur_img);
  std::vector<HistValue> cur(kW), a(kW), b(kW);
  std::vector<float> sum(kW);
  ASSERT_NE(prev, full);
  band.apply(0, total, cur_img, GradientKind::kCentralDifference, full.data(), kW, kH, prev.data(), cur.data(),
             BandScratch{a.data(), b.data(), sum.data()});
  EXPECT_EQ(prev, cur);
}

TEST(BandCompensation, NoBandWhenDisabledOrOtherAxisSlow) {
  const Scene scene;
  Config c;
  c.band_compensation_fraction = Config::kBandCompensationDesignFraction;
  BandCompensation band;
  band.allocate(Axis::kX, 4, kW, 0);
  band.reset();
  std::vector<HistValue> tmp(kW);
  const float other_flow[4] = {2.f, 2.f, 2.f, 2.f};
  float total = 0.f;
  band.store(0, scene.frame(60), c, AxisMotion{true, 0.1f}, AxisMotion{true, 1.f}, kW, kH, tmp.data());  // < 1.5
  EXPECT_EQ(band.horizon(c, AxisMotion{true, 0.1f}, 2.f, other_flow, RingIndex{4, 1}, 1, total), 0);
  c.band_compensation_fraction = 0.f;
  band.store(0, scene.frame(60), c, AxisMotion{true, 0.1f}, AxisMotion{true, 2.f}, kW, kH, tmp.data());
  EXPECT_EQ(band.horizon(c, AxisMotion{true, 0.1f}, 2.f, other_flow, RingIndex{4, 1}, 1, total), 0);
}

}  // namespace
}  // namespace edgeflight::edgeflow
