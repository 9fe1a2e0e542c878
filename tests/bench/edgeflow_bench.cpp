// EdgeFlow speed on real 128x96 stereo-board frames (take3), its stages, and the OpenCV
// baselines (Shi-Tomasi + single-level Lucas-Kanade, DIS ultrafast) on the same frames.
// After the run: EdgeFlow state size and the LK / EdgeFlow ratio of median real times.
//
//   build/bin/edgeflow_bench [--benchmark_repetitions=N]   (default 5 repetitions)
// Frames: take3 of the recorded dataset (testsupport::dataset_dir(): $EF_DATASET_DIR, default
// ../shared/datasets/stereoboard_downward beside the repository; ./edgeflight fetch-data gets it).
// The baselines come from ground_station/baselines (ef_baselines, built only with OpenCV).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "edgeflight/dataset/stereoboard.hpp"
#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/edgeflow/histogram.hpp"
#include "edgeflight/edgeflow/line_fit.hpp"
#include "edgeflight/edgeflow/matching.hpp"
#include "edgeflight/edgeflow/refine.hpp"
#include "edgeflight/edgeflow/stereo.hpp"
#include "edgeflight/testsupport/dataset.hpp"

#ifdef EF_HAVE_BASELINES
#include <opencv2/core/utility.hpp>

#include "edgeflight/baselines/optical_flow.hpp"
#endif

namespace ef = edgeflight::edgeflow;
namespace ds = edgeflight::dataset;

namespace {

constexpr std::size_t kMaxFrames = 64;

struct Frames {
  std::vector<ds::GrayImage> left;
  std::vector<ds::GrayImage> right;
  std::string error;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames out;
    const std::string missing = edgeflight::testsupport::dataset_missing("take3");
    if (!missing.empty()) {
      out.error = missing;
      return out;
    }
    const std::string dir = (edgeflight::testsupport::dataset_dir() / "take3").string();
    ds::Sequence seq;
    if (!ds::open_sequence(dir, ds::SequenceOptions{}, seq, out.error)) return out;
    for (std::size_t i = 0; i < seq.frames.size() && out.left.size() < kMaxFrames; ++i) {
      if (seq.frames[i].repeated_image || seq.frames[i].unreadable) continue;
      ds::StereoFrame fr;
      if (!ds::load_frame(seq, i, fr, out.error, 128, 96)) continue;
      out.left.push_back(std::move(fr.left));
      out.right.push_back(std::move(fr.right));
    }
    if (out.left.size() < 2) out.error = "fewer than 2 frames loaded from " + dir + ": " + out.error;
    return out;
  }();
  return f;
}

ef::ImageView view(const ds::GrayImage& g) { return ef::ImageView{g.pixels.data(), g.width, g.height, g.width}; }

bool have_frames(benchmark::State& state) {
  if (frames().left.size() < 2) {
    state.SkipWithError(frames().error.c_str());
    return false;
  }
  return true;
}

struct Hists {
  std::vector<std::vector<ef::HistValue>> x, y, rx;
};

const Hists& hists() {
  static const Hists h = [] {
    Hists out;
    for (std::size_t i = 0; i < frames().left.size(); ++i) {
      std::vector<ef::HistValue> x(128), y(96), rx(128);
      ef::edge_histograms(view(frames().left[i]), ef::GradientKind::kCentralDifference, x.data(), y.data());
      ef::edge_histogram_x(view(frames().right[i]), ef::GradientKind::kCentralDifference, rx.data());
      out.x.push_back(x);
      out.y.push_back(y);
      out.rx.push_back(rx);
    }
    return out;
  }();
  return h;
}

void BM_EdgeFlowUpdate(benchmark::State& state) {
  if (!have_frames(state)) return;
  const Frames& f = frames();
  ef::EdgeFlow flow(ef::Config{});
  double t = 0.0;
  std::size_t i = 0;
  for (auto _ : state) {
    const ef::FlowResult r = flow.update(view(f.left[i]), view(f.right[i]), ef::Shift{}, t);
    benchmark::DoNotOptimize(r);
    t += 0.14;
    i = (i + 1) % f.left.size();
  }
}
BENCHMARK(BM_EdgeFlowUpdate);

void BM_Histograms(benchmark::State& state) {
  if (!have_frames(state)) return;
  const Frames& f = frames();
  std::vector<ef::HistValue> x(128), y(96), rx(128);
  std::size_t i = 0;
  for (auto _ : state) {
    ef::edge_histograms(view(f.left[i]), ef::GradientKind::kCentralDifference, x.data(), y.data());
    ef::edge_histogram_x(view(f.right[i]), ef::GradientKind::kCentralDifference, rx.data());
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(rx.data());
    i = (i + 1) % f.left.size();
  }
}
BENCHMARK(BM_Histograms);

void BM_Matching(benchmark::State& state) {
  if (!have_frames(state)) return;
  const Hists& h = hists();
  std::vector<float> disp(128), contrast(128);
  std::vector<std::uint8_t> valid(128);
  const ef::MatchParams mp;
  std::size_t i = 1;
  for (auto _ : state) {
    ef::match_local(h.x[i - 1].data(), h.x[i].data(), 128, mp, disp.data(), valid.data(), contrast.data());
    ef::match_local(h.y[i - 1].data(), h.y[i].data(), 96, mp, disp.data(), valid.data(), contrast.data());
    benchmark::DoNotOptimize(disp.data());
    i = i + 1 < h.x.size() ? i + 1 : 1;
  }
}
BENCHMARK(BM_Matching);

// Line fit stage of both axes: trimmed least squares + Gauss-Newton refinement.
void BM_LineFit(benchmark::State& state) {
  if (!have_frames(state)) return;
  const Hists& h = hists();
  const ef::MatchParams mp;
  struct Axis {
    std::vector<float> disp;
    std::vector<std::uint8_t> valid;
  };
  std::vector<Axis> ax, ay;
  for (std::size_t i = 1; i < h.x.size(); ++i) {
    Axis a{std::vector<float>(128), std::vector<std::uint8_t>(128)};
    Axis b{std::vector<float>(96), std::vector<std::uint8_t>(96)};
    ef::match_local(h.x[i - 1].data(), h.x[i].data(), 128, mp, a.disp.data(), a.valid.data(), nullptr);
    ef::match_local(h.y[i - 1].data(), h.y[i].data(), 96, mp, b.disp.data(), b.valid.data(), nullptr);
    ax.push_back(a);
    ay.push_back(b);
  }
  std::vector<std::uint8_t> vx(128), vy(96);
  std::size_t i = 0;
  for (auto _ : state) {
    std::copy(ax[i].valid.begin(), ax[i].valid.end(), vx.begin());
    std::copy(ay[i].valid.begin(), ay[i].valid.end(), vy.begin());
    ef::LineFit fx = ef::fit_line_trimmed(ax[i].disp.data(), vx.data(), 128);
    ef::LineFit fy = ef::fit_line_trimmed(ay[i].disp.data(), vy.data(), 96);
    fx = ef::refine_line(h.x[i].data(), h.x[i + 1].data(), 128, vx.data(), fx);
    fy = ef::refine_line(h.y[i].data(), h.y[i + 1].data(), 96, vy.data(), fy);
    benchmark::DoNotOptimize(fx);
    benchmark::DoNotOptimize(fy);
    i = (i + 1) % ax.size();
  }
}
BENCHMARK(BM_LineFit);

void BM_Stereo(benchmark::State& state) {
  if (!have_frames(state)) return;
  const Hists& h = hists();
  const ef::StereoParams sp;
  std::size_t i = 0;
  for (auto _ : state) {
    const ef::StereoMatch m = ef::match_stereo(h.x[i].data(), h.rx[i].data(), 128, sp);
    benchmark::DoNotOptimize(m);
    i = (i + 1) % h.x.size();
  }
}
BENCHMARK(BM_Stereo);

#ifdef EF_HAVE_BASELINES
// The paper's baseline: Shi-Tomasi corners on the previous frame, single-level pyramidal LK.
// One OpenCV baseline on consecutive left images, single-threaded like EdgeFlow.
template <typename Flow>
void run_baseline(benchmark::State& state, const Flow& flow) {
  if (!have_frames(state)) return;
  const Frames& f = frames();
  cv::setNumThreads(1);
  std::size_t i = 1;
  for (auto _ : state) {
    const auto m = flow(f.left[i - 1].pixels.data(), f.left[i].pixels.data(), f.left[i].width, f.left[i].height);
    benchmark::DoNotOptimize(m);
    i = i + 1 < f.left.size() ? i + 1 : 1;
  }
}

void BM_OpenCvLucasKanade(benchmark::State& state) {
  edgeflight::baselines::LkParams params;
  params.min_distance_px = 3.0;
  edgeflight::baselines::LucasKanade lk(params);
  run_baseline(state, [&](const std::uint8_t* a, const std::uint8_t* b, int w, int h) { return lk.track(a, b, w, h); });
}
BENCHMARK(BM_OpenCvLucasKanade);

void BM_OpenCvDis(benchmark::State& state) {
  edgeflight::baselines::Dis dis;
  run_baseline(state, [&](const std::uint8_t* a, const std::uint8_t* b, int w, int h) { return dis.calc(a, b, w, h); });
}
BENCHMARK(BM_OpenCvDis);
#endif

// Console output as usual, plus the median real time [ns] of every benchmark.
class MedianCollector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const std::string name = r.run_name.function_name;
      const double to_ns = benchmark::GetTimeUnitMultiplier(benchmark::kNanosecond) /
                           benchmark::GetTimeUnitMultiplier(r.time_unit);
      const double ns = r.GetAdjustedRealTime() * to_ns;
      const double cpu = r.GetAdjustedCPUTime() * to_ns;
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") {
          median_ns[name] = ns;
          median_cpu_ns[name] = cpu;
        }
      } else {
        single_ns[name].push_back(ns);
        single_cpu_ns[name].push_back(cpu);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  // Median real (wall) time [ns]; cpu = true: median CPU time of the benchmark thread.
  double median(const std::string& name, bool cpu = false) const {
    const auto& agg = cpu ? median_cpu_ns : median_ns;
    const auto& singles = cpu ? single_cpu_ns : single_ns;
    if (auto it = agg.find(name); it != agg.end()) return it->second;
    if (auto it = singles.find(name); it != singles.end() && !it->second.empty()) {
      std::vector<double> v = it->second;
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    }
    return -1.0;
  }

 private:
  std::map<std::string, double> median_ns, median_cpu_ns;
  std::map<std::string, std::vector<double>> single_ns, single_cpu_ns;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  bool has_reps = false;
  for (int i = 1; i < argc; ++i) has_reps = has_reps || std::string(argv[i]).rfind("--benchmark_repetitions", 0) == 0;
  std::string reps = "--benchmark_repetitions=5";
  if (!has_reps) args.push_back(reps.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  const ef::EdgeFlow probe(ef::Config{});
  std::printf("state_bytes=%zu\n", probe.state_bytes());
  std::printf("scratch_bytes=%zu\n", probe.scratch_bytes());
  // Wall-clock medians are what the issue asks for; CPU medians are printed too because on a
  // shared machine the wall clock also counts time the benchmark thread spent descheduled.
  const double e = reporter.median("BM_EdgeFlowUpdate");
  const double e_cpu = reporter.median("BM_EdgeFlowUpdate", true);
  if (e > 0) std::printf("edgeflow_update_median_us=%.3f (cpu %.3f)\n", e / 1000.0, e_cpu / 1000.0);
  const double lk = reporter.median("BM_OpenCvLucasKanade");
  const double lk_cpu = reporter.median("BM_OpenCvLucasKanade", true);
  const double dis = reporter.median("BM_OpenCvDis");
  const double dis_cpu = reporter.median("BM_OpenCvDis", true);
  if (e > 0 && lk > 0) std::printf("ratio_lk_over_edgeflow=%.1f (cpu %.1f)\n", lk / e, lk_cpu / e_cpu);
  if (e > 0 && dis > 0) std::printf("ratio_dis_over_edgeflow=%.1f (cpu %.1f)\n", dis / e, dis_cpu / e_cpu);
  if (lk < 0) std::printf("ratio_lk_over_edgeflow=n/a (OpenCV baselines not built or not run)\n");
  return 0;
}
