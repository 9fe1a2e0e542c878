// Camera and scene effects of the sensor model: each one does what its key says, and off is off.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "edgeflight/sim/camera_effects.hpp"
#include "edgeflight/sim/renderer.hpp"
#include "edgeflight/sim/simulator.hpp"
#include "effects_off.hpp"

namespace edgeflight::sim {
namespace {

using test::clean_camera;

double mean_of(const std::vector<std::uint8_t>& v) {
  double s = 0.0;
  for (std::uint8_t p : v) s += p;
  return s / static_cast<double>(v.size());
}

TEST(CameraEffects, GainJitterHasTheConfiguredRelativeSpread) {
  CameraConfig cam = clean_camera();
  cam.gain_jitter_rel_std = 0.04;
  std::vector<std::uint8_t> px(64 * 64, 120);
  auto tex = std::make_shared<const Texture>(Texture::from_gray(px.data(), 64, 64, 64, 0.01));
  StereoRenderer r(cam, tex, 5);
  BodyPose pose;
  pose.p_WB_m.z() = -1.0;
  std::vector<std::uint8_t> left(static_cast<std::size_t>(cam.width_px * cam.height_px)), right(left.size());
  double s = 0.0, s2 = 0.0;
  const int frames = 400;
  for (int k = 0; k < frames; ++k) {
    ASSERT_TRUE(r.render(std::span<const BodyPose>(&pose, 1), left.data(), right.data(), 40'000'000ULL * k));
    const double g = mean_of(left) / 120.0 - 1.0;
    EXPECT_NEAR(mean_of(right) / 120.0 - 1.0, g, 0.01) << "one gain for the pair";
    s += g;
    s2 += g * g;
  }
  const double std_rel = std::sqrt(s2 / frames - (s / frames) * (s / frames));
  EXPECT_NEAR(std_rel, 0.04, 0.005);
}

TEST(CameraEffects, FlickerIsASineOfTheStamp) {
  CameraConfig cam = clean_camera();
  cam.flicker_amplitude_rel = 0.1;
  cam.flicker_hz = 10.0;
  FrameGain g(cam, 1);
  EXPECT_NEAR(g.next(0), 1.0, 1e-6);
  EXPECT_NEAR(g.next(25'000'000), 1.1, 1e-6);   // a quarter period
  EXPECT_NEAR(g.next(75'000'000), 0.9, 1e-6);
  EXPECT_NEAR(g.next(1'700'000'000'025'000'000ULL), 1.1, 1e-5) << "epoch-sized stamps keep the phase";
  FrameGain off(clean_camera(), 1);
  EXPECT_EQ(off.next(25'000'000), 1.0f);
  // 7.3331 Hz has no whole number of periods in 1000 s: the phase stays the stamp's across it
  // (the reference in long double: 64-bit mantissa, ~1e-9 cycles at an epoch).
  cam.flicker_hz = 7.3331;
  FrameGain g7(cam, 1);
  for (const std::uint64_t t_ns : {999'990'000'000ULL, 1'000'010'000'000ULL, 1'700'000'000'123'000'000ULL}) {
    const long double cycles = static_cast<long double>(t_ns) * 1e-9L * 7.3331L;
    const auto phase = static_cast<double>(cycles - std::floor(cycles));
    EXPECT_NEAR(g7.next(t_ns), 1.0 + 0.1 * std::sin(2.0 * M_PI * phase), 1e-4) << t_ns;
  }
}

TEST(CameraEffects, FrameBlurIsABoxOfTheSetLengthPerAxis) {
  const int w = 128, h = 96;
  FrameBlur blur(w, h);
  std::vector<float> img(static_cast<std::size_t>(w * h));
  // One bright column: a box of length L spreads its unit mass over L pixels of each row,
  // conserving the sum, centre tap 1/L, the end taps the fraction of the box over them.
  for (const double len : {1.0, 1.6, 3.0, 4.25}) {
    std::fill(img.begin(), img.end(), 0.0f);
    for (int y = 0; y < h; ++y) img[static_cast<std::size_t>(y * w + 64)] = 1.0f;
    blur.set(len, 1.0);
    blur.apply(img.data());
    const float* row = img.data() + 40 * w;
    double mass = 0.0, spread = 0.0;
    for (int x = 0; x < w; ++x) mass += row[x], spread += row[x] * (x - 64) * (x - 64);
    EXPECT_NEAR(mass, 1.0, 1e-5) << len;
    EXPECT_NEAR(row[64], 1.0 / len, 1e-5) << len;
    // Variance of a box of length L sampled on unit pixels: (L^2 - 1) / 12 for odd integer L.
    if (len == 3.0) EXPECT_NEAR(spread, (9.0 - 1.0) / 12.0 * 1.0, 0.01);
    EXPECT_FLOAT_EQ(img[static_cast<std::size_t>(10 * w + 64)], row[64]) << "every row alike";
  }
  // Along x only: a single bright pixel stays in its row.
  blur.set(3.0, 1.0);
  std::fill(img.begin(), img.end(), 0.0f);
  img[static_cast<std::size_t>(48 * w + 64)] = 1.0f;
  blur.apply(img.data());
  EXPECT_NEAR(img[static_cast<std::size_t>(48 * w + 65)], 1.0 / 3.0, 1e-6);
  EXPECT_EQ(img[static_cast<std::size_t>(47 * w + 64)], 0.0f) << "nothing along y";
  EXPECT_EQ(img[static_cast<std::size_t>(49 * w + 65)], 0.0f) << "nothing along y";
  blur.set(1.0, 3.0);
  std::fill(img.begin(), img.end(), 0.0f);
  img[static_cast<std::size_t>(48 * w + 10)] = 1.0f;
  blur.apply(img.data());
  EXPECT_NEAR(img[static_cast<std::size_t>(47 * w + 10)], 1.0 / 3.0, 1e-6) << "along y";
  EXPECT_NEAR(img[static_cast<std::size_t>(48 * w + 11)], 0.0, 1e-9);
  blur.set(NAN, INFINITY);
  EXPECT_FLOAT_EQ(blur.length_x_px(), 1.0f) << "NaN: none";
  EXPECT_FLOAT_EQ(blur.length_y_px(), 2.0f * FrameBlur::kMaxRadius + 1.0f) << "clamped";
}

TEST(CameraEffects, BlurFollowsTheImageMotionOverTheBlurTime) {
  CameraConfig cam = clean_camera();
  std::vector<std::uint8_t> px(256 * 256);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 24);
  auto tex = std::make_shared<const Texture>(Texture::from_gray(px.data(), 256, 256, 256, 0.004));
  StereoRenderer r(cam, tex, 5);
  BodyPose pose;
  pose.p_WB_m.z() = -1.0;
  // Motion along body x (north) moves the image along one image axis only (the default mount).
  StereoRenderer::BlurSpan span{pose, pose};
  span.to.p_WB_m.x() += 0.05;
  double du = 0.0, dv = 0.0;
  ASSERT_TRUE(r.centre_motion_px(span.from, span.to, du, dv));
  EXPECT_NEAR(std::abs(du) + std::abs(dv), 0.05 * r.fy_px(), 0.05 * r.fy_px() * 0.02) << du << " " << dv;
  EXPECT_LT(std::min(std::abs(du), std::abs(dv)), 1e-6);
  const std::size_t n = static_cast<std::size_t>(cam.width_px * cam.height_px);
  std::vector<std::uint8_t> l0(n), r0(n), l1(n), r1(n), l2(n), r2(n);
  ASSERT_TRUE(r.render(std::span<const BodyPose>(&pose, 1), l0.data(), r0.data()));
  ASSERT_TRUE(r.render(std::span<const BodyPose>(&pose, 1), l1.data(), r1.data(), 0, &span));
  auto energy = [&](const std::vector<std::uint8_t>& img, bool along_x) {
    double e = 0.0;
    for (int y = 1; y < cam.height_px - 1; ++y)
      for (int x = 1; x < cam.width_px - 1; ++x)
        e += std::abs(img[y * cam.width_px + x + (along_x ? 1 : cam.width_px)] - img[y * cam.width_px + x]);
    return e;
  };
  const bool along_x = std::abs(du) > std::abs(dv);
  // A box along one axis over random texels lowers the differences across it too (it averages
  // them), less than along it; motion along the other body axis swaps the two.
  const double along = energy(l1, along_x) / energy(l0, along_x), across = energy(l1, !along_x) / energy(l0, !along_x);
  EXPECT_LT(along, 0.6) << "blurred along the motion";
  EXPECT_LT(along, 0.9 * across) << "more than across it";
  StereoRenderer::BlurSpan east{pose, pose};
  east.to.p_WB_m.y() += 0.05;
  ASSERT_TRUE(r.render(std::span<const BodyPose>(&pose, 1), l2.data(), r2.data(), 0, &east));
  EXPECT_LT(energy(l2, !along_x) / energy(l0, !along_x), 0.9 * energy(l2, along_x) / energy(l0, along_x))
      << "east: the other image axis";
  EXPECT_NEAR(energy(r1, along_x) / energy(r0, along_x), energy(l1, along_x) / energy(l0, along_x), 0.05)
      << "one blur for both cameras";
  StereoRenderer::BlurSpan still{pose, pose};
  ASSERT_TRUE(r.render(std::span<const BodyPose>(&pose, 1), l2.data(), r2.data(), 0, &still));
  EXPECT_EQ(l2, l0) << "no motion, no blur";
}

TEST(CameraEffects, BlurTimeIsHalfNormalAndClampedToThePeriod) {
  CameraConfig cam = clean_camera();
  cam.blur_time_period_fraction = 0.02;  // of a 1 s period: 20 ms
  FrameTiming t(cam, 4, 1.0);
  double s1 = 0.0, s2 = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double b = t.next().blur_time_s;
    ASSERT_GE(b, 0.0);
    s1 += b, s2 += b * b;
  }
  EXPECT_NEAR(s1 / n, 0.02 * std::sqrt(2.0 / M_PI), 0.0005);
  EXPECT_NEAR(s2 / n, 0.02 * 0.02, 0.00002);
  cam.blur_time_period_fraction = 1.0;
  FrameTiming short_period(cam, 4, 0.02);
  int clamped = 0;
  for (int k = 0; k < n; ++k) {
    const double b = short_period.next().blur_time_s;
    ASSERT_LE(b, 0.02) << "at most one period";
    clamped += b == 0.02 ? 1 : 0;
  }
  EXPECT_NEAR(static_cast<double>(clamped) / n, 0.317, 0.02) << "|N| > 1 clamped";
  FrameTiming off(clean_camera(), 4, 0.04);
  EXPECT_EQ(off.next().blur_time_s, 0.0);
}

TEST(CameraEffects, RadialDistortionMovesContentByK1RSquared) {
  CameraConfig cam = clean_camera();
  cam.distortion_k1 = 0.1;
  const double fx = 100.0, fy = 100.0, cx = 63.5, cy = 47.5;
  LensDistortion d(cam, fx, fy, cx, cy);
  ASSERT_TRUE(d.active());
  const std::size_t n = static_cast<std::size_t>(cam.width_px * cam.height_px);
  std::vector<float> u_in(n), out(n);
  for (std::size_t i = 0; i < n; ++i) u_in[i] = static_cast<float>(i % static_cast<std::size_t>(cam.width_px));
  d.apply(u_in.data(), out.data());
  for (int v : {10, 47, 80}) {
    for (int u : {5, 40, 100, 120}) {
      // The output pixel shows the undistorted point x_u with x_d = x_u (1 + k1 r_u^2).
      const double xu = (out[static_cast<std::size_t>(v * cam.width_px + u)] - cx) / fx;
      const double xd = (u - cx) / fx, yd = (v - cy) / fy;
      const double yu = yd * xu / xd;  // radial: the same scale on both axes
      EXPECT_NEAR(xu * (1.0 + 0.1 * (xu * xu + yu * yu)), xd, 2e-3) << u << "," << v;
    }
  }
  EXPECT_FALSE(LensDistortion(clean_camera(), fx, fy, cx, cy).active());
}

struct FrameRecorder : SimulatorSink {
  std::vector<std::uint64_t> stamps;
  std::vector<std::uint64_t> truth_stamps;
  std::vector<std::vector<std::uint8_t>> frames;
  std::vector<std::uint64_t> delivered_ns;  // the simulator's clock when the frame arrived
  const Simulator* sim = nullptr;
  void on_ground_truth(const GroundTruth& g) override {
    if (g.trigger == GroundTruth::Trigger::kCamera) truth_stamps.push_back(g.stamp_ns);
  }
  void on_frame(const StereoFrameView& f) override {
    stamps.push_back(f.stamp_ns);
    if (sim != nullptr) delivered_ns.push_back(sim->time_ns());
    frames.emplace_back(f.left, f.left + static_cast<std::size_t>(f.width_px * f.height_px));
  }
};

TEST(CameraEffects, DroppedRepeatedFramesAndStampJitterAtTheirRates) {
  SimConfig c;
  c.texture.procedural_size_px = 256;
  c.vehicle.initial_height_m = 1.0;
  c.camera.frame_drop_rate = 0.1;
  c.camera.frame_repeat_rate = 0.15;
  c.camera.stamp_jitter_period_fraction = 0.075;  // 3 ms at the default 25 Hz: well inside the clamp
  auto run = [](const SimConfig& config, FrameRecorder& rec) {
    Simulator sim(config);
    rec.sim = &sim;
    AttitudeSetpoint sp;
    sp.roll_rad = 0.05;
    sp.height_ref_m = 1.0;
    sp.armed = true;
    sim.set_attitude_setpoint(sp);
    sim.step_until(0.4, rec);  // fresh set-point, then hover
    sim.step_until(60.0, rec);
    return sim.counters();
  };
  FrameRecorder rec;
  const SimulatorCounters k = run(c, rec);
  const double slots = static_cast<double>(k.frames + k.frames_dropped);
  EXPECT_NEAR(static_cast<double>(k.frames_dropped) / slots, 0.1, 0.02);
  EXPECT_NEAR(static_cast<double>(k.frames_repeated) / slots, 0.15, 0.025);
  ASSERT_EQ(rec.frames.size(), k.frames);
  std::uint64_t identical = 0;
  double e2 = 0.0;
  for (std::size_t i = 1; i < rec.frames.size(); ++i) {
    identical += rec.frames[i] == rec.frames[i - 1];
    EXPECT_GT(rec.stamps[i], rec.stamps[i - 1]) << "stamps keep increasing";
  }
  for (std::size_t i = 0; i < rec.stamps.size(); ++i) {
    const double e = static_cast<double>(static_cast<std::int64_t>(rec.stamps[i] - rec.truth_stamps[i])) * 1e-9;
    e2 += e * e;
  }
  EXPECT_EQ(identical, k.frames_repeated) << "a repeat is the previous frame byte for byte (noise makes others differ)";
  // Regular stamps over irregular captures: every stamp is a whole camera tick, the error is in
  // the exposure instant (the truth's stamp).
  const auto period_ns = static_cast<std::uint64_t>(std::llround(1e9 / c.camera.rate_hz));
  std::uint64_t off_tick = 0, truth_off_tick = 0;
  for (std::size_t i = 0; i < rec.stamps.size(); ++i) {
    off_tick += rec.stamps[i] % period_ns != 0;
    truth_off_tick += rec.truth_stamps[i] % period_ns != 0;
  }
  EXPECT_EQ(off_tick, 0u);
  EXPECT_GT(truth_off_tick, rec.stamps.size() * 9 / 10);
  // Nothing arrives before the instant it is stamped with, nor before its exposure has ended.
  ASSERT_EQ(rec.delivered_ns.size(), rec.stamps.size());
  const auto half_exposure_ns = static_cast<std::uint64_t>(0.5 * c.camera.exposure_s * 1e9);
  std::uint64_t waited = 0;
  for (std::size_t i = 0; i < rec.stamps.size(); ++i) {
    EXPECT_GE(rec.delivered_ns[i], rec.stamps[i]) << i;
    EXPECT_GE(rec.delivered_ns[i], rec.truth_stamps[i] + half_exposure_ns) << i;
    waited += rec.delivered_ns[i] > rec.truth_stamps[i] + half_exposure_ns + 1'000'000;  // > a 1 kHz step
  }
  EXPECT_GT(waited, 0u) << "some stamp errors exceed half the exposure: those frames wait for their stamp";
  EXPECT_NEAR(std::sqrt(e2 / static_cast<double>(rec.stamps.size())), 0.075 / c.camera.rate_hz, 0.0004);
  FrameRecorder again;
  run(c, again);
  EXPECT_EQ(again.frames, rec.frames);
  EXPECT_EQ(again.stamps, rec.stamps);
}

double texel_std(const Texture& t, int x0, int x1) {
  const auto& l = t.level(0);
  double s = 0.0, s2 = 0.0, n = 0.0;
  for (int y = 0; y < l.height; ++y) {
    for (int x = x0; x < x1; ++x) {
      const double v = l.texels[static_cast<std::size_t>(y * l.width + x)];
      s += v, s2 += v * v, n += 1.0;
    }
  }
  return std::sqrt(s2 / n - (s / n) * (s / n));
}

TEST(SceneEffects, PlainFloorBandAndTexturelessPatches) {
  TextureConfig t;
  test::scene_effects_off(t);
  const Texture clean = Texture::from_config(t);
  TextureConfig band = t;
  band.plain_floor_start_m = 2.0;
  band.plain_floor_width_m = 1.0;
  band.plain_floor_contrast = 0.05;
  const Texture banded = Texture::from_config(band);
  // 5 mm texels: the band is texel columns 400..599 (s = north / 5 mm).
  EXPECT_NEAR(texel_std(banded, 410, 590), 0.05 * texel_std(clean, 410, 590), 0.5);
  EXPECT_NEAR(texel_std(banded, 0, 390), texel_std(clean, 0, 390), 1e-3);

  TextureConfig patches = t;
  patches.textureless_fraction = 0.3;
  patches.textureless_contrast = 0.0;
  const Texture patched = Texture::from_config(patches);
  const auto& a = clean.level(0);
  const auto& b = patched.level(0);
  double mean = 0.0;
  for (float v : a.texels) mean += v;
  mean /= static_cast<double>(a.texels.size());
  std::size_t flat = 0;
  for (float v : b.texels) flat += std::fabs(v - mean) < 1e-3;
  EXPECT_NEAR(static_cast<double>(flat) / static_cast<double>(b.texels.size()), 0.3, 0.05);
  EXPECT_EQ(Texture::from_config(t).level(0).texels, a.texels) << "off: the mat unchanged";
}

}  // namespace
}  // namespace edgeflight::sim
