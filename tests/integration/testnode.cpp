// ef_testnode: small real DDS participants that integration tests run as separate processes.
//   frames-pub / frames-sub : StereoFrames with content derived from their sequence number, so the
//                             subscriber can verify every byte;
//   state-pub / state-sub   : one transient-local ControllerStatus for late-joiner tests.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "edgeflight/runtime/app.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/frame_qos.hpp"

namespace runtime = edgeflight::runtime;
namespace testsupport = edgeflight::testsupport;
namespace msg = edgeflight::msg;

namespace {

// Deterministic bytes per (seq, camera): xorshift32 seeded from both.
void fill_pattern(std::uint32_t seq, std::uint32_t camera, std::vector<std::uint8_t>& out) {
  out.resize(testsupport::kFrameWidthPx * testsupport::kFrameHeightPx);
  std::uint32_t x = seq * 2654435761u ^ (camera + 1) * 40503u ^ 0x9e3779b9u;
  if (x == 0) x = 1;
  for (auto& b : out) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = static_cast<std::uint8_t>(x >> 24);
  }
}

using testsupport::frame_reader_qos;
using testsupport::frame_writer_qos;

struct Args {
  runtime::CommonOptions common;
  int count = 1000;
  double rate_hz = 500;
  double timeout_s = 30;
  double wait_match_s = 15;
  bool reliable = false;
  std::uint32_t value = 42;
  double imu_lag_ms = 0.0;
  int depth = 0;  // frames-sub: reader history depth (0 = the preset's)
};

int frames_pub(const Args& a) {
  runtime::Node node(runtime::node_options(a.common, "testnode_pub"));
  auto& pub = node.advertise<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), frame_writer_qos(a.reliable));
  const std::uint64_t start = runtime::monotonic_ns();
  if (a.count > 0) {  // a bounded run waits for its reader so that no frame is sent into the void
    while (pub.matched() == 0 && runtime::monotonic_ns() - start < static_cast<std::uint64_t>(a.wait_match_s * 1e9)) {
      if (node.executor().spin_for(10'000'000) != 0 || node.executor().stopping()) return 0;
    }
    if (pub.matched() == 0) {
      std::fprintf(stderr, "frames-pub: no subscriber matched\n");
      return 1;
    }
    // The writer sees the match before the reader has finished matching the writer (with
    // data-sharing the reader only follows samples written after that); frames written in
    // between would be lost to a reader that has not joined yet.
    node.executor().spin_for(1'000'000'000);
  }
  msg::StereoFrame f;
  f.width_px(testsupport::kFrameWidthPx);
  f.height_px(testsupport::kFrameHeightPx);
  f.source("test");
  std::uint32_t seq = 0;
  node.executor().add_timer(static_cast<std::uint64_t>(1e9 / a.rate_hz), [&] {
    if (a.count > 0 && seq >= static_cast<std::uint32_t>(a.count)) {
      node.request_stop();
      return;
    }
    f.seq(seq);
    f.stamp_ns(runtime::realtime_ns());
    fill_pattern(seq, 0, f.left());
    fill_pattern(seq, 1, f.right());
    if (!pub.publish(f)) spdlog::warn("write of frame {} failed", seq);
    ++seq;
  });
  node.spin();
  if (a.count > 0 && a.reliable) {
    // Give reliable delivery time to finish before the writer goes away.
    pub.writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
  }
  std::printf("published=%u failed=%llu\n", seq, static_cast<unsigned long long>(pub.failed()));
  return 0;
}

int frames_sub(const Args& a) {
  runtime::Node node(runtime::node_options(a.common, "testnode_sub"));
  std::uint64_t received = 0, bad = 0, gaps = 0, reordered = 0;
  std::int64_t last_seq = -1;
  std::vector<std::uint8_t> expect;
  auto qos = frame_reader_qos(a.reliable);
  if (a.depth > 0 && !a.reliable) qos.history().depth = a.depth;
  node.subscribe<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), qos,
                                   [&](const msg::StereoFrame& f, const runtime::SampleMeta&) {
    ++received;
    bool ok = f.width_px() == testsupport::kFrameWidthPx && f.height_px() == testsupport::kFrameHeightPx;
    fill_pattern(f.seq(), 0, expect);
    ok = ok && f.left() == expect;
    fill_pattern(f.seq(), 1, expect);
    ok = ok && f.right() == expect;
    if (!ok) ++bad;
    const auto s = static_cast<std::int64_t>(f.seq());
    if (last_seq >= 0 && s <= last_seq) ++reordered;
    if (last_seq >= 0 && s > last_seq + 1) gaps += static_cast<std::uint64_t>(s - last_seq - 1);
    last_seq = s;
    if (a.count > 0 && received >= static_cast<std::uint64_t>(a.count)) node.request_stop();
  });
  if (a.count > 0) {
    node.executor().add_timer(static_cast<std::uint64_t>(a.timeout_s * 1e9), [&] { node.request_stop(); });
  }
  node.spin();
  std::printf("received=%llu bad=%llu gaps=%llu reordered=%llu last_seq=%lld\n",
              static_cast<unsigned long long>(received), static_cast<unsigned long long>(bad),
              static_cast<unsigned long long>(gaps), static_cast<unsigned long long>(reordered),
              static_cast<long long>(last_seq));
  std::fflush(stdout);
  if (a.count > 0 && received < static_cast<std::uint64_t>(a.count)) return 3;
  return bad == 0 && reordered == 0 ? 0 : 4;
}

// A textured ground (blurred noise) for frames that EdgeFlow can really match.
std::vector<std::uint8_t> make_texture(int size) {
  std::vector<std::uint8_t> t(static_cast<std::size_t>(size * size));
  std::uint32_t x = 12345;
  std::vector<int> noise(t.size());
  for (auto& v : noise) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    v = static_cast<int>(x >> 24);
  }
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) {
      int s = 0;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) s += noise[static_cast<std::size_t>(((r + dr + size) % size) * size + (c + dc + size) % size)];
      }
      t[static_cast<std::size_t>(r * size + c)] = static_cast<std::uint8_t>(s / 9);
    }
  }
  return t;
}

void crop(const std::vector<std::uint8_t>& tex, int size, int x0, int y0, int w, int h, std::vector<std::uint8_t>& out) {
  out.resize(static_cast<std::size_t>(w * h));
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) out[static_cast<std::size_t>(r * w + c)] = tex[static_cast<std::size_t>(((y0 + r) % size) * size + (x0 + c) % size)];
  }
}

// Good frames with known motion mixed with every kind of bad input, for edgeflow_service.
// Prints one line per frame it sends ("sent seq=.. kind=.. stamp=..") so the test can compare.
int frame_script(const Args& a) {
  runtime::Node node(runtime::node_options(a.common, "testnode_script"));
  auto& frames = node.advertise<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), runtime::QosPreset::kSensor);
  auto& imu = node.advertise<msg::ImuSample>(node.topic(runtime::topic::kImu), runtime::QosPreset::kSensor);
  const std::uint64_t start = runtime::monotonic_ns();
  while (frames.matched() == 0 && runtime::monotonic_ns() - start < static_cast<std::uint64_t>(a.wait_match_s * 1e9)) {
    node.executor().spin_for(10'000'000);
  }
  if (frames.matched() == 0) {
    std::fprintf(stderr, "frame-script: no subscriber matched\n");
    return 1;
  }
  node.executor().spin_for(1'000'000'000);
  const int tex_size = 512;
  const auto tex = make_texture(tex_size);
  std::uint64_t stamp = 1'000'000'000'000ull;
  std::uint32_t seq = 0;
  int step = 0;
  struct Item { const char* kind; int w, h; };
  std::vector<Item> script;
  for (int i = 0; i < 6; ++i) script.push_back({"good", 128, 96});
  script.push_back({"bad_length", 128, 96});
  script.push_back({"zero_size", 0, 0});
  script.push_back({"oversized", 1000, 1000});
  script.push_back({"old_stamp", 128, 96});
  script.push_back({"bad_right_length", 128, 96});
  for (int i = 0; i < 5; ++i) script.push_back({"good", 128, 96});
  for (int i = 0; i < 5; ++i) script.push_back({"good_small", 64, 48});
  msg::StereoFrame f;
  f.source("test");
  msg::ImuSample s;
  std::uint32_t imu_seq = 0;
  std::uint64_t imu_stamp = stamp - 100'000'000ull;
  std::uint64_t last_good_stamp = stamp;
  node.executor().add_timer(50'000'000ull, [&] {
    // IMU at 10 samples per frame, one of them NaN once.
    for (int k = 0; k < 10; ++k) {
      imu_stamp += 5'000'000ull;
      s.stamp_ns(imu_stamp);
      s.seq(imu_seq++);
      const double wx = (imu_seq == 25) ? std::nan("") : 0.0;
      s.gyro_rad_s({wx, 0.0, 0.0});
      imu.publish(s);
    }
    if (step >= static_cast<int>(script.size())) {
      if (step++ > static_cast<int>(script.size()) + 20) node.request_stop();
      return;
    }
    const Item& it = script[static_cast<std::size_t>(step)];
    const std::string kind = it.kind;
    // A stale frame repeats the stamp of the last frame the service accepted.
    if (kind == "old_stamp") {
      f.stamp_ns(last_good_stamp);
    } else {
      stamp += 50'000'000ull;
      f.stamp_ns(stamp);
    }
    if (kind.rfind("good", 0) == 0) last_good_stamp = stamp;
    f.seq(seq++);
    f.width_px(static_cast<std::uint16_t>(it.w));
    f.height_px(static_cast<std::uint16_t>(it.h));
    const int shift = step;  // content moves 1 px/frame toward -x (camera moves +x)
    if (kind == "zero_size" || kind == "oversized") {
      f.left().assign(100, 0);
      f.right().assign(100, 0);
    } else {
      crop(tex, tex_size, 100 + shift, 200, it.w, it.h, f.left());
      crop(tex, tex_size, 100 + shift + 6, 200, it.w, it.h, f.right());
      if (kind == "bad_length") f.left().pop_back();
      if (kind == "bad_right_length") f.right().resize(10);
    }
    frames.publish(f);
    std::printf("sent seq=%u kind=%s stamp=%llu\n", f.seq(), it.kind, static_cast<unsigned long long>(f.stamp_ns()));
    std::fflush(stdout);
    ++step;
  });
  node.spin();
  return 0;
}

// --count frames at 25 Hz over a texture moving 1 px/frame, with a 500 Hz IMU (a varying roll and
// pitch rate) whose samples are published --imu-lag-ms after their stamps, as from a slow IMU
// link, from 0.5 s before the first frame (a reader that joins late still has it by then); the
// IMU stops 15 frames before the end. Stamps follow the schedule, never the wall clock,
// and a late timer catches up on every tick it missed, so two runs send the same samples.
int imu_lag_script(const Args& a) {
  runtime::Node node(runtime::node_options(a.common, "testnode_imu_lag"));
  auto& frames = node.advertise<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), runtime::QosPreset::kSensor);
  auto imu_qos = runtime::writer_qos(runtime::QosPreset::kSensor, node.dds_publisher());
  imu_qos.history().depth = runtime::kDeepSensorDepth;
  auto& imu = node.advertise<msg::ImuSample>(node.topic(runtime::topic::kImu), imu_qos);
  const std::uint64_t start = runtime::monotonic_ns();
  while ((frames.matched() == 0 || imu.matched() == 0) &&
         runtime::monotonic_ns() - start < static_cast<std::uint64_t>(a.wait_match_s * 1e9)) {
    node.executor().spin_for(10'000'000);
  }
  if (frames.matched() == 0 || imu.matched() == 0) {
    std::fprintf(stderr, "imu-lag-script: no subscriber matched\n");
    return 1;
  }
  node.executor().spin_for(1'000'000'000);  // the reader follows the match a little later
  constexpr int kTex = 512;
  constexpr std::uint64_t kTickNs = 2'000'000, kBaseNs = 1'000'000'000'000ull;
  constexpr int kTicksPerFrame = 20;
  constexpr int kFirstFrameTick = 250;  // the IMU runs 0.5 s before the camera, as on a vehicle
  const auto tex = make_texture(kTex);
  const int lag_ticks = static_cast<int>(std::lround(a.imu_lag_ms * 1e6 / static_cast<double>(kTickNs)));
  const int last_imu_tick = kFirstFrameTick + (a.count - 15) * kTicksPerFrame;
  msg::StereoFrame f;
  f.source("test");
  f.width_px(testsupport::kFrameWidthPx);
  f.height_px(testsupport::kFrameHeightPx);
  msg::ImuSample s;
  int tick = 0;
  const std::uint64_t t0 = runtime::monotonic_ns();
  node.executor().add_timer(kTickNs, [&] {
    const auto due = static_cast<int>((runtime::monotonic_ns() - t0) / kTickNs);
    for (; tick <= due; ++tick) {
      const int k = tick - lag_ticks;  // the IMU sample sent now
      if (k >= 0 && k <= last_imu_tick) {
        const double t = static_cast<double>(k) * 0.002;
        s.stamp_ns(kBaseNs + static_cast<std::uint64_t>(k) * kTickNs);
        s.seq(static_cast<std::uint32_t>(k));
        s.gyro_rad_s({0.1 + 0.05 * std::sin(7.0 * t), 0.03 * std::cos(5.0 * t), 0.0});
        imu.publish(s);
      }
      const int i = (tick - kFirstFrameTick) / kTicksPerFrame;
      if (tick >= kFirstFrameTick && (tick - kFirstFrameTick) % kTicksPerFrame == 0 && i < a.count) {
        f.seq(static_cast<std::uint32_t>(i));
        f.stamp_ns(kBaseNs + static_cast<std::uint64_t>(tick) * kTickNs);
        crop(tex, kTex, 100 + i, 200, testsupport::kFrameWidthPx, testsupport::kFrameHeightPx, f.left());
        crop(tex, kTex, 106 + i, 200, testsupport::kFrameWidthPx, testsupport::kFrameHeightPx, f.right());
        frames.publish(f);
        std::printf("sent seq=%d mono_ns=%llu\n", i, static_cast<unsigned long long>(runtime::monotonic_ns()));
      }
      if (i >= a.count + 25) node.request_stop();  // 1 s for the last frames to stop waiting
    }
  });
  node.spin();
  std::fflush(stdout);
  return 0;
}

int state_pub(const Args& a) {
  runtime::Node node(runtime::node_options(a.common, "testnode_state"));
  auto& pub = node.advertise<msg::ControllerStatus>(node.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState);
  msg::ControllerStatus s;
  s.seq(a.value);
  s.stamp_ns(runtime::realtime_ns());
  s.mode(msg::MODE_HOVER);
  s.last_command_seq(7);
  pub.publish(s);
  std::printf("state published seq=%u\n", a.value);
  std::fflush(stdout);
  return node.spin();
}

int state_sub(const Args& a) {
  runtime::Node node(runtime::node_options(a.common, "testnode_state_sub"));
  bool got = false;
  node.subscribe<msg::ControllerStatus>(node.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                        [&](const msg::ControllerStatus& s, const runtime::SampleMeta&) {
    std::printf("state received seq=%u mode=%d\n", s.seq(), static_cast<int>(s.mode()));
    if (s.seq() == a.value) {
      got = true;
      node.request_stop();
    }
  });
  node.executor().add_timer(static_cast<std::uint64_t>(a.timeout_s * 1e9), [&] { node.request_stop(); });
  node.spin();
  return got ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ef_testnode: DDS participants for integration tests"};
  app.require_subcommand(1);
  auto a = std::make_shared<Args>();
  int (*run)(const Args&) = nullptr;
  auto add = [&](const char* name, int (*fn)(const Args&)) {
    auto* c = app.add_subcommand(name);
    runtime::add_common_options(*c, a->common, false);
    c->add_option("--count", a->count);
    c->add_option("--rate", a->rate_hz)->check(CLI::Range(1.0, 100000.0));
    c->add_option("--timeout", a->timeout_s);
    c->add_option("--wait-match", a->wait_match_s);
    c->add_option("--value", a->value);
    c->add_flag("--reliable", a->reliable);
    c->add_option("--imu-lag-ms", a->imu_lag_ms);
    c->add_option("--depth", a->depth);
    c->final_callback([&run, fn] { run = fn; });
  };
  add("frames-pub", frames_pub);
  add("frames-sub", frames_sub);
  add("state-pub", state_pub);
  add("state-sub", state_sub);
  add("frame-script", frame_script);
  add("imu-lag-script", imu_lag_script);
  return runtime::run_main("ef_testnode", argc, argv, app, a->common, [&] { return run(*a); });
}
