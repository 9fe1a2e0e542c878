// Stereo rendering cost of the simulator: one 128x96 pair with the default camera (the sensor
// model: read noise, frame gain, vignetting, disparity offset, the per-frame blur over a motion
// of 2 cm (2-3 px), no sub-exposure motion blur) over the default scene at 1 m with some attitude.
// Target: <= 1 ms median on one core, so a 25 Hz simulation leaves the CPU to the stack.
//   build/bin/render_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

#include "edgeflight/sim/renderer.hpp"
#include "edgeflight/sim/simulator.hpp"

namespace {

using edgeflight::sim::BodyPose;
using edgeflight::sim::CameraConfig;
using edgeflight::sim::StereoRenderer;
using edgeflight::sim::TextureConfig;
using edgeflight::sim::Texture;

struct Scene {
  CameraConfig camera;
  std::shared_ptr<const Texture> texture;
  std::vector<BodyPose> poses;  // slightly different each frame, as in flight
  Scene() {
    const TextureConfig t;
    texture = std::make_shared<const Texture>(Texture::from_config(t));
    for (int i = 0; i < 64; ++i) {
      BodyPose p;
      p.p_WB_m = Eigen::Vector3d(0.01 * i, -0.005 * i, -1.0);
      p.rpy_rad = Eigen::Vector3d(0.10, -0.08, 0.3 + 0.01 * i);
      poses.push_back(p);
    }
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// Renders `sub_exposures` poses per pair (1 = no motion blur), cycling through the scene's poses.
void render_pairs(benchmark::State& state, std::size_t sub_exposures) {
  const Scene& s = scene();
  StereoRenderer renderer(s.camera, s.texture, 1);
  const std::size_t n = static_cast<std::size_t>(s.camera.width_px * s.camera.height_px);
  std::vector<std::uint8_t> left(n), right(n);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t first = i++ % (s.poses.size() - sub_exposures - 1);
    const StereoRenderer::BlurSpan blur{s.poses[first], s.poses[first + 2]};
    renderer.render(std::span<const BodyPose>(&s.poses[first], sub_exposures), left.data(), right.data(), 40'000'000ULL * i,
                    &blur);
    benchmark::DoNotOptimize(left.data());
    benchmark::DoNotOptimize(right.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_RenderStereoPair(benchmark::State& state) { render_pairs(state, 1); }
BENCHMARK(BM_RenderStereoPair)->Unit(benchmark::kMicrosecond);

void BM_RenderStereoPairMotionBlur4(benchmark::State& state) { render_pairs(state, 4); }
BENCHMARK(BM_RenderStereoPairMotionBlur4)->Unit(benchmark::kMicrosecond);

// One simulated second of the whole simulator (1 kHz physics, 500 Hz IMU, 25 Hz stereo).
void BM_SimulateOneSecond(benchmark::State& state) {
  struct Null : edgeflight::sim::SimulatorSink {} sink;
  edgeflight::sim::SimConfig config;
  for (auto _ : state) {
    state.PauseTiming();
    edgeflight::sim::Simulator sim(config, scene().texture);
    state.ResumeTiming();
    sim.step_until(1.0, sink);
    benchmark::DoNotOptimize(sim.time_ns());
  }
}
BENCHMARK(BM_SimulateOneSecond)->Unit(benchmark::kMillisecond);

// The figure the issue asks for, printed on its own line: median over many single renders.
void print_median() {
  const Scene& s = scene();
  StereoRenderer renderer(s.camera, s.texture, 1);
  const std::size_t n = static_cast<std::size_t>(s.camera.width_px * s.camera.height_px);
  std::vector<std::uint8_t> left(n), right(n);
  std::vector<double> us;
  for (int i = 0; i < 1000; ++i) {
    const std::size_t k = static_cast<std::size_t>(i) % (s.poses.size() - 2);
    const StereoRenderer::BlurSpan blur{s.poses[k], s.poses[k + 2]};
    const auto t0 = std::chrono::steady_clock::now();
    renderer.render(std::span<const BodyPose>(&s.poses[k], 1), left.data(), right.data(),
                    40'000'000ULL * static_cast<std::uint64_t>(i), &blur);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::nth_element(us.begin(), us.begin() + static_cast<std::ptrdiff_t>(us.size() / 2), us.end());
  const double median = us[us.size() / 2];
  std::printf("render_bench: stereo pair %dx%d x2, median %.1f us over %zu renders (target <= 1000 us): %s\n",
              s.camera.width_px, s.camera.height_px, median, us.size(), median <= 1000.0 ? "PASS" : "FAIL");
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  print_median();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
