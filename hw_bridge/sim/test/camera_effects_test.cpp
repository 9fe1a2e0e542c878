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
