// `efctl sensor-stats` core on synthetic frames with planted, known properties.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "edgeflight/offline/sensor_stats.hpp"
#include "edgeflight/sim/renderer.hpp"

using namespace edgeflight::offline;
namespace sim = edgeflight::sim;

namespace {

constexpr int kW = 128, kH = 96;

// Random 8x8 blocks: flat inside (where noise is measured), edges between them.
std::vector<double> scene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(60.0, 190.0);
  std::vector<double> blocks((kW / 8) * (kH / 8));
  for (double& v : blocks) v = u(rng);
  std::vector<double> s(kW * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) s[static_cast<std::size_t>(y * kW + x)] = blocks[static_cast<std::size_t>((y / 8) * (kW / 8) + x / 8)];
  return s;
}

// Independent random pixels: every column textured, the mean nearly the same every frame.
std::vector<double> fine_scene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(60.0, 190.0);
  std::vector<double> s(kW * kH);
  for (double& v : s) v = u(rng);
  return s;
}

std::vector<std::uint8_t> expose(const std::vector<double>& radiance, double gain, double noise_std, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise_std);
  std::vector<std::uint8_t> img(radiance.size());
  for (std::size_t i = 0; i < img.size(); ++i) {
    img[i] = static_cast<std::uint8_t>(std::clamp(std::lround(gain * radiance[i] + n(rng)), 0L, 255L));
  }
  return img;
}

// The simulator's camera with read noise only (no gain steps, no vignetting) and its play mat:
// rendered frames whose motion and blur the tests plant.
sim::CameraConfig quiet_camera() {
  sim::CameraConfig cam;
  cam.read_noise_std_dn = 1.0;
  cam.gain_jitter_rel_std = 0.0;
  cam.vignetting = 0.0;
  return cam;
}

std::shared_ptr<const sim::Texture> play_mat() {
  static const auto texture = std::make_shared<const sim::Texture>(sim::Texture::play_mat(3, 1024, 0.005));
  return texture;
}

}  // namespace

TEST(SensorStats, RecoversKnownNoiseDespiteMovingPixels) {
  std::mt19937 rng(7);
  const std::vector<double> left = scene(rng), right = scene(rng);
  for (double sigma : {1.0, 2.5}) {
    SensorStatsAccumulator acc(kW, kH);
    for (int k = 0; k < 40; ++k) {
      std::vector<std::uint8_t> l = expose(left, 1.0, sigma, rng), r = expose(right, 1.0, sigma, rng);
      // A small object moving through the view: 1 % of the pixels change completely.
      for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 12; ++x) l[static_cast<std::size_t>(y * kW + (x + 3 * k) % kW)] = static_cast<std::uint8_t>(rng() & 255u);
      acc.add(0.125 * k, l.data(), r.data(), true);
    }
    const SensorStats s = acc.finish();
    EXPECT_EQ(s.noise_pairs, 39);
    EXPECT_NEAR(s.noise_std_dn, sigma, 0.05 * sigma) << "sigma " << sigma;
  }
}

TEST(SensorStats, NoiseOnlyFromStaticUsablePairs) {
  std::mt19937 rng(8);
  const std::vector<double> left = scene(rng);
  SensorStatsAccumulator acc(kW, kH);
  for (int k = 0; k < 10; ++k) {
    const std::vector<std::uint8_t> l = expose(left, 1.0, 2.0, rng);
    acc.add(0.1 * k, l.data(), nullptr, k < 4);  // frames 0..3 at rest: 3 pairs
  }
  EXPECT_EQ(acc.finish().noise_pairs, 3);
  SensorStatsAccumulator moving(kW, kH);
  const std::vector<std::uint8_t> l = expose(left, 1.0, 2.0, rng);
  moving.add(0.0, l.data(), nullptr, false);
  moving.add(0.1, l.data(), nullptr, false);
  EXPECT_TRUE(std::isnan(moving.finish().noise_std_dn)) << "no pair at rest: no figure";
}

TEST(SensorStats, CountsPlantedDroppedAndRepeatedFrames) {
  std::mt19937 rng(9);
  const std::vector<double> left = scene(rng), right = scene(rng);
  SensorStatsAccumulator acc(kW, kH);
  double t = 0.0;
  std::vector<std::uint8_t> l, r;
  for (int k = 0; k < 41; ++k) {
    // one dropped frame at k = 20, three in a row at k = 35 (a gap of four periods), a burst at
    // k = 10 (saved 16 ms after its predecessor)
    t += k == 20 ? 0.25 : k == 35 ? 0.5 : k == 10 ? 0.016 : 0.125 + 0.004 * (k % 3 - 1);
    if (k != 30) {  // frame 30 repeats frame 29 byte for byte
      l = expose(left, 1.0, 1.5, rng);
      r = expose(right, 1.0, 1.5, rng);
    }
    if (k == 25) {
      acc.add_stamp_only(t);  // an unreadable frame is not a drop
    } else {
      acc.add(t, l.data(), r.data(), false);
    }
  }
  const SensorStats s = acc.finish();
  EXPECT_EQ(s.intervals, 40);
  EXPECT_EQ(s.dropped, 4);
  EXPECT_EQ(s.repeated, 1);
  EXPECT_EQ(s.bursts, 1);
  EXPECT_DOUBLE_EQ(s.dropped_rate, 4.0 / 44.0);  // per frame slot: 40 intervals + 4 missing frames
  EXPECT_DOUBLE_EQ(s.repeated_rate, 1.0 / 40.0);
  EXPECT_NEAR(s.median_interval_s, 0.125, 1e-9);
  EXPECT_NEAR(s.jitter_std_s, 0.004 * std::sqrt(2.0 / 3.0), 0.0002);  // the burst is not jitter
}

TEST(SensorStats, CountsFramesWithARowBandSentAgain) {
  std::mt19937 rng(4);
  const std::vector<double> left = scene(rng), right = scene(rng);
  SensorStatsAccumulator acc(kW, kH);
  std::vector<std::uint8_t> l, r, prev_l;
  for (int k = 0; k < 30; ++k) {
    l = expose(left, 1.0, 1.5, rng);
    r = expose(right, 1.0, 1.5, rng);
    // Every third frame: rows [k, k + 27) are the previous frame's again; frame 14 repeats whole.
    if (k > 0 && k % 3 == 0) std::copy_n(prev_l.begin() + k * kW, 27 * kW, l.begin() + k * kW);
    if (k == 14) l = prev_l;
    acc.add(0.1 * k, l.data(), r.data(), false);
    prev_l = l;
  }
  const SensorStats s = acc.finish();
  EXPECT_EQ(s.partly_stale, 9) << "k = 3, 6, ..., 27; the whole repeat is not one";
  EXPECT_NEAR(s.stale_rows_mean, 27.0, 1e-9);
  EXPECT_NEAR(s.partly_stale_rate, 9.0 / 29.0, 1e-12);
}

// The simulator's own vignetting (its renderer over a flat floor, fields of view 57.4 x 44.5
// deg, not equal: rho is an ellipse in pixels) is measured back as configured.
TEST(SensorStats, MeasuresTheRenderersVignetting) {
  sim::CameraConfig cam;
  cam.read_noise_std_dn = 0.0;
  cam.gain_jitter_rel_std = 0.0;
  cam.right_disparity_offset_px = 0.0;
  cam.vignetting = 0.3;
  const std::vector<std::uint8_t> flat(64 * 64, 150);
  auto texture = std::make_shared<const sim::Texture>(sim::Texture::from_gray(flat.data(), 64, 64, 64, 0.01));
  sim::StereoRenderer renderer(cam, texture, 1);
  std::vector<std::uint8_t> l(static_cast<std::size_t>(cam.width_px * cam.height_px)), r(l.size());
  sim::BodyPose pose;
  pose.p_WB_m = {0.0, 0.0, -1.0};
  const std::vector<sim::BodyPose> poses{pose};
  ASSERT_TRUE(renderer.render(poses, l.data(), r.data(), 0));
  SensorStatsOptions o;
  o.fov_x_rad = cam.fov_x_rad;
  o.fov_y_rad = cam.fov_y_rad;
  SensorStatsAccumulator acc(cam.width_px, cam.height_px, o);
  for (int k = 0; k < 4; ++k) acc.add(0.125 * k, l.data(), r.data(), true);
  EXPECT_NEAR(acc.finish().vignetting, 0.3, 0.005);
}

TEST(SensorStats, VignettingAndGainStepsAreMeasured) {
  std::mt19937 rng(10);
  std::normal_distribution<double> gain_noise(0.0, 0.02);
  const double v = 0.3;
  const double cx = 0.5 * (kW - 1), cy = 0.5 * (kH - 1);
  // Pinhole offsets, as the renderer: (u - cx) / fx with fx = (w / 2) / tan(fov_x / 2).
  const double fx = 0.5 * kW / std::tan(0.5 * SensorStatsOptions{}.fov_x_rad);
  const double fy = 0.5 * kH / std::tan(0.5 * SensorStatsOptions{}.fov_y_rad);
  const double r2c = cx * cx / (fx * fx) + cy * cy / (fy * fy);
  SensorStatsAccumulator acc(kW, kH);
  for (int k = 0; k < 60; ++k) {
    std::vector<double> rad = fine_scene(rng);  // a new scene every frame averages to flat
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const double dx = (x - cx) / fx, dy = (y - cy) / fy;
        rad[static_cast<std::size_t>(y * kW + x)] *= 1.0 - v * (dx * dx + dy * dy) / r2c;
      }
    const std::vector<std::uint8_t> l = expose(rad, 1.0 + gain_noise(rng), 1.0, rng);
    acc.add(0.125 * k, l.data(), nullptr, true);
  }
  const SensorStats s = acc.finish();
  EXPECT_NEAR(s.vignetting, v, 0.02);
  EXPECT_LT(s.corner_to_centre, 0.8);
  // Independent per-frame gains: the relative change has sqrt(2) times their spread.
  EXPECT_NEAR(s.static_mean_rel_change_std, 0.02 * std::sqrt(2.0), 0.006);
}

TEST(SensorStats, FlatFramesAreTexturelessTexturedAreNot) {
  std::mt19937 rng(11);
  const std::vector<double> flat(kW * kH, 120.0), textured = fine_scene(rng);
  SensorStatsAccumulator acc(kW, kH);
  for (int k = 0; k < 10; ++k) {
    const std::vector<std::uint8_t> l = expose(k < 4 ? flat : textured, 1.0, 0.5, rng);
    acc.add(0.125 * k, l.data(), nullptr, false);
  }
  const SensorStats s = acc.finish();
  EXPECT_NEAR(s.textureless_frame_fraction, 0.4, 1e-9);
  EXPECT_NEAR(s.textureless_column_fraction, 0.4, 1e-9);
}

TEST(SensorStats, StaticRunsShorterThanTheMinimumAreCleared) {
  SensorStatsOptions o;
  o.static_min_frames = 3;
  const std::vector<double> speed{0.0, 0.0, 1.0, 0.0, 0.0, 0.0, NAN, 0.0};
  const std::vector<double> rate(speed.size(), 0.0);
  const std::vector<std::uint8_t> s = static_frames(speed, rate, o);
  EXPECT_EQ(s, (std::vector<std::uint8_t>{0, 0, 0, 1, 1, 1, 0, 0}));
}

// Frames rendered over the simulator's play mat, moving at 0.35 m/s at 1.3 m (about 5 px per
// 0.143 s interval, as the takes), exposed at their regular stamps minus a known Gaussian error:
// the capture jitter is measured back from the image motion; exact stamps read near zero.
TEST(SensorStats, CaptureJitterFromImageMotion) {
  const sim::CameraConfig cam = quiet_camera();
  sim::StereoRenderer renderer(cam, play_mat(), 1);
  std::vector<std::uint8_t> l(static_cast<std::size_t>(cam.width_px * cam.height_px)), r(l.size());
  const double interval_s = 0.143, speed_m_s = 0.35;
  auto measured = [&](double jitter_s) -> double {
    std::mt19937 rng(12);
    std::normal_distribution<double> e(0.0, jitter_s);
    SensorStatsAccumulator acc(cam.width_px, cam.height_px);
    for (int k = 0; k < 240; ++k) {
      const double stamp_s = interval_s * k;
      const double exposed_s = stamp_s - (jitter_s > 0.0 ? e(rng) : 0.0);
      sim::BodyPose pose;
      // Along north and east at once (both image axes); the texture repeats every 5.12 m.
      const double along = speed_m_s * exposed_s;
      pose.p_WB_m = {0.8 * along, 0.6 * along, -1.3};
      const std::vector<sim::BodyPose> poses{pose};
      if (!renderer.render(poses, l.data(), r.data(), static_cast<std::uint64_t>(k))) return NAN;
      acc.add(stamp_s, l.data(), r.data(), false);
    }
    const SensorStats st = acc.finish();
    EXPECT_GT(st.capture_residuals, 150);
    return st.capture_jitter_std_s;
  };
  const double floor_s = measured(0.0);
  std::printf("capture jitter: exact stamps %.4f s\n", floor_s);
  EXPECT_LT(floor_s, 0.006);
  const double planted = 0.032;  // 0.22 of the interval
  EXPECT_NEAR(measured(planted), planted, 0.2 * planted);
}

TEST(SensorStats, SharpnessChangeFollowsAPlantedPerFrameBlur) {
  // Frames of the play mat blurred per frame by a planted motion (the renderer's blur span:
  // a random distance along north, one image axis): the spread of ln(edge energy) between
  // consecutive frames grows on that axis and stays near its floor on the other, and without
  // blur both are near zero (noise and texture change only).
  auto measured = [](double blur_std_m) {
    const sim::CameraConfig cam = quiet_camera();
    sim::StereoRenderer renderer(cam, play_mat(), 1);
    std::vector<std::uint8_t> l(static_cast<std::size_t>(cam.width_px * cam.height_px)), r(l.size());
    SensorStatsAccumulator acc(cam.width_px, cam.height_px);
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0.0, blur_std_m > 0.0 ? blur_std_m : 1.0);
    double du = 0.0, dv = 0.0;
    for (int k = 0; k < 120; ++k) {
      sim::BodyPose pose;
      pose.p_WB_m = {0.01 * k, 0.0, -1.3};
      sim::StereoRenderer::BlurSpan span{pose, pose};
      if (blur_std_m > 0.0) span.to.p_WB_m.x() += std::abs(g(rng));
      renderer.centre_motion_px(span.from, span.to, du, dv);
      const std::vector<sim::BodyPose> poses{pose};
      EXPECT_TRUE(renderer.render(poses, l.data(), r.data(), static_cast<std::uint64_t>(k), &span));
      acc.add(0.1 * k, l.data(), r.data(), false);
    }
    return std::make_pair(acc.finish(), std::abs(du) > std::abs(dv));
  };
  const auto [none, none_x] = measured(0.0);
  const auto [blurred, along_x] = measured(0.02);  // ~2 px of motion per 0.02 m at 1.3 m
  const double on_none = along_x ? none.sharpness_change_x : none.sharpness_change_y;
  const double on = along_x ? blurred.sharpness_change_x : blurred.sharpness_change_y;
  const double across = along_x ? blurred.sharpness_change_y : blurred.sharpness_change_x;
  std::printf("sharpness change: none %.3f / %.3f; blurred along the motion %.3f, across %.3f\n",
              none.sharpness_change_x, none.sharpness_change_y, on, across);
  EXPECT_GT(none.sharpness_pairs, 100);
  EXPECT_LT(none.sharpness_change_x, 0.03);
  EXPECT_LT(none.sharpness_change_y, 0.03);
  EXPECT_GT(on, 4.0 * on_none);
  EXPECT_GT(on, 2.0 * across) << "a blur along one axis shows on that axis";
}

TEST(SensorStats, RowTimingSplitOfFramesWhoseHalvesAreCapturedApart) {
  // Each frame's bottom half is taken d_k intervals after its top half (d_k ~ N(0, planted)),
  // over the play mat at a steady 0.35 m/s: the pair's split is d_k - d_k-1, std planted * sqrt 2.
  auto measured = [](double planted) {
    const sim::CameraConfig cam = quiet_camera();
    sim::StereoRenderer renderer(cam, play_mat(), 1);
    const std::size_t n = static_cast<std::size_t>(cam.width_px * cam.height_px), half = n / 2;
    std::vector<std::uint8_t> l(n), r(n), l2(n), r2(n);
    SensorStatsAccumulator acc(cam.width_px, cam.height_px);
    std::mt19937 rng(21);
    std::normal_distribution<double> d(0.0, planted > 0.0 ? planted : 1.0);
    const double interval_s = 0.143;
    auto pose_at = [](double t) {
      sim::BodyPose p;
      p.p_WB_m = {0.8 * 0.35 * t, 0.6 * 0.35 * t, -1.3};
      return std::vector<sim::BodyPose>{p};
    };
    for (int k = 0; k < 160; ++k) {
      const double t = interval_s * k, late = planted > 0.0 ? d(rng) * interval_s : 0.0;
      EXPECT_TRUE(renderer.render(pose_at(t), l.data(), r.data(), static_cast<std::uint64_t>(2 * k)));
      EXPECT_TRUE(renderer.render(pose_at(t + late), l2.data(), r2.data(), static_cast<std::uint64_t>(2 * k + 1)));
      std::copy(l2.begin() + static_cast<std::ptrdiff_t>(half), l2.end(), l.begin() + static_cast<std::ptrdiff_t>(half));
      std::copy(r2.begin() + static_cast<std::ptrdiff_t>(half), r2.end(), r.begin() + static_cast<std::ptrdiff_t>(half));
      acc.add(t, l.data(), r.data(), false);
    }
    return acc.finish();
  };
  const SensorStats one_instant = measured(0.0), apart = measured(0.3);
  std::printf("row-timing split: one instant %.3f (beyond 0.25: %.3f), planted 0.3 -> %.3f (beyond %.3f)\n",
              one_instant.row_timing_split_std_intervals, one_instant.row_timing_split_beyond_fraction, apart.row_timing_split_std_intervals,
              apart.row_timing_split_beyond_fraction);
  EXPECT_GT(one_instant.row_timing_pairs, 100);
  EXPECT_LT(one_instant.row_timing_split_std_intervals, 0.05);
  EXPECT_LT(one_instant.row_timing_split_beyond_fraction, 0.02);
  EXPECT_NEAR(apart.row_timing_split_std_intervals, 0.3 * std::sqrt(2.0), 0.25 * 0.3 * std::sqrt(2.0));
}
