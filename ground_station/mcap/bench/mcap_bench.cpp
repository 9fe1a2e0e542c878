// Throughput of the MCAP writer for 24.6 KB stereo frames (2 x 128 x 96, the stereo board) per
// compression, of the reader, and of decoding/printing one frame. Recording needs >= 1000 frames/s.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/print.hpp"
#include "edgeflight/mcap/mcap.hpp"

namespace ei = edgeflight::introspection;
namespace em = edgeflight::mcap;

namespace {

// A StereoFrame payload with smooth texture plus sensor noise, so compressors see realistic data.
std::vector<std::uint8_t> frame_payload(int index) {
  std::mt19937 rng(static_cast<std::uint32_t>(index));
  std::normal_distribution<double> noise(0.0, 3.0);
  ei::Value v = ei::Value::make_struct();
  v.add("stamp_ns", ei::Value::make_uint(1'000'000'000ull + static_cast<std::uint64_t>(index) * 1'000'000ull));
  v.add("seq", ei::Value::make_uint(static_cast<std::uint64_t>(index)));
  v.add("width_px", ei::Value::make_uint(128));
  v.add("height_px", ei::Value::make_uint(96));
  v.add("exposure_s", ei::Value::make_float(0.002));
  v.add("source", ei::Value::make_string("bench"));
  for (const char* side : {"left", "right"}) {
    std::vector<std::uint8_t> img(128 * 96);
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x) {
        const double t = 128 + 60 * std::sin(0.21 * (x + index)) * std::cos(0.17 * y) + noise(rng);
        img[static_cast<std::size_t>(y * 128 + x)] = static_cast<std::uint8_t>(std::clamp(t, 0.0, 255.0));
      }
    v.add(side, ei::Value::make_bytes(std::move(img)));
  }
  std::vector<std::uint8_t> out;
  std::string error;
  if (!ei::encode_cdr(ei::builtin_registry(), "edgeflight::msg::StereoFrame", v, out, error)) std::abort();
  return out;
}

const std::vector<std::vector<std::uint8_t>>& frames() {
  static const auto f = [] {
    std::vector<std::vector<std::uint8_t>> v;
    for (int k = 0; k < 64; ++k) v.push_back(frame_payload(k));
    return v;
  }();
  return f;
}

std::string bench_path() {
  return (std::filesystem::temp_directory_path() / ("ef_mcap_bench_" + std::to_string(::getpid()) + ".mcap")).string();
}

void BM_WriteStereoFrames(benchmark::State& state) {
  const auto compression = static_cast<em::Compression>(state.range(0));
  const std::string path = bench_path();
  const int per_file = 1000;
  std::uint64_t bytes_in = 0, bytes_out = 0;
  for (auto _ : state) {
    em::WriterOptions o;
    o.compression = compression;
    em::Writer w;
    if (!w.open(path, o)) {
      state.SkipWithError(w.error().c_str());
      return;
    }
    const auto text = ei::builtin_registry().schema_text("edgeflight::msg::StereoFrame");
    const auto ch = w.add_channel(w.add_schema("edgeflight::msg::StereoFrame", "omgidl", *text), "bench/stereo_frame",
                                  "cdr", {});
    for (int k = 0; k < per_file; ++k) {
      const auto& f = frames()[static_cast<std::size_t>(k) % frames().size()];
      const std::uint64_t t = static_cast<std::uint64_t>(k) * 1'000'000ull;  // 1 kHz
      w.write(ch, static_cast<std::uint32_t>(k), t, t, f);
      bytes_in += f.size();
    }
    w.close();
    bytes_out += w.bytes_written();
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations() * per_file);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes_in));
  state.counters["file_ratio"] = static_cast<double>(bytes_out) / static_cast<double>(std::max<std::uint64_t>(1, bytes_in));
}
BENCHMARK(BM_WriteStereoFrames)
    ->Arg(static_cast<int>(em::Compression::kNone))
    ->Arg(static_cast<int>(em::Compression::kZstd))
    ->Arg(static_cast<int>(em::Compression::kLz4))
    ->Unit(benchmark::kMillisecond);

void BM_ReadIndexed(benchmark::State& state) {
  const std::string path = bench_path();
  {
    em::WriterOptions o;
    o.compression = em::Compression::kZstd;
    em::Writer w;
    w.open(path, o);
    const auto ch = w.add_channel(w.add_schema("T", "omgidl", std::string_view("")), "t", "cdr", {});
    for (int k = 0; k < 1000; ++k) w.write(ch, 0, static_cast<std::uint64_t>(k), 0, frames()[static_cast<std::size_t>(k) % 64]);
    w.close();
  }
  em::Reader r;
  std::string error;
  r.open(path, error);
  for (auto _ : state) {
    std::size_t n = 0;
    r.read([&](const em::MessageView& v) { n += v.data.size(); return true; });
    benchmark::DoNotOptimize(n);
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_ReadIndexed)->Unit(benchmark::kMillisecond);

void BM_DecodeStereoFrame(benchmark::State& state) {
  const auto& f = frames()[0];
  for (auto _ : state) {
    auto r = ei::decode_cdr(ei::builtin_registry(), "edgeflight::msg::StereoFrame", f);
    benchmark::DoNotOptimize(r.ok);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodeStereoFrame);

void BM_TextStereoFrame(benchmark::State& state) {
  const auto r = ei::decode_cdr(ei::builtin_registry(), "edgeflight::msg::StereoFrame", frames()[0]);
  for (auto _ : state) benchmark::DoNotOptimize(ei::to_text(r.value));
}
BENCHMARK(BM_TextStereoFrame);

}  // namespace

BENCHMARK_MAIN();
