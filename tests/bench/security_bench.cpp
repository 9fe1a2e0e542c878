// The cost of DDS Security on the biggest stream, StereoFrame (128x96 stereo pair, 24.6 KB):
// one publisher (this process) and one subscriber (a child process), first plain, then with the
// governance and identities of deploy/security/make-pki.sh (publisher air, subscriber ground).
// Two runs each: 25 Hz best-effort (the camera's rate: latency p50/p99/max, write to take in the
// subscriber) and reliable as fast as the writer can go (sustained throughput). Prints, never
// asserts.
//
//   security_bench [--domain N] [--frames-25hz N] [--frames-fast N]
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include "edgeflight/runtime/app.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/frame_qos.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace runtime = edgeflight::runtime;
namespace ts = edgeflight::testsupport;
namespace msg = edgeflight::msg;

namespace {

struct SubArgs {
  runtime::CommonOptions common;
  int count = 0;
  bool reliable = false;
  double timeout_s = 60;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

// Child: takes frames, prints one line of figures. Latency: the publisher stamps each frame with
// the wall clock just before write(); the subscriber reads the same host's clock on take.
int run_sub(const SubArgs& a) {
  auto opts = runtime::node_options(a.common, "security_bench_sub");
  opts.heartbeat_period_s = 0;
  runtime::Node node(opts);
  std::vector<double> latency_us;
  latency_us.reserve(static_cast<std::size_t>(a.count));
  std::uint64_t first_ns = 0, last_ns = 0;
  node.subscribe<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), ts::frame_reader_qos(a.reliable),
                                   [&](const msg::StereoFrame& f, const runtime::SampleMeta&) {
    const std::uint64_t now = runtime::realtime_ns();
    if (first_ns == 0) first_ns = now;
    last_ns = now;
    latency_us.push_back(static_cast<double>(now - f.stamp_ns()) * 1e-3);
    if (static_cast<int>(latency_us.size()) >= a.count) node.request_stop();
  });
  node.executor().add_timer(static_cast<std::uint64_t>(a.timeout_s * 1e9), [&] { node.request_stop(); });
  // Frames the writer could not send never come: stop 3 s after the last one instead of waiting.
  node.executor().add_timer(500'000'000, [&] {
    if (last_ns != 0 && runtime::realtime_ns() - last_ns > 3'000'000'000ull) node.request_stop();
  });
  node.spin();
  std::printf("received=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f span_s=%.6f\n", latency_us.size(),
              percentile(latency_us, 0.5), percentile(latency_us, 0.99),
              latency_us.empty() ? 0.0 : *std::max_element(latency_us.begin(), latency_us.end()),
              static_cast<double>(last_ns - first_ns) * 1e-9);
  return 0;
}

struct Figures {
  bool ok = false;
  std::string error;
  std::uint64_t write_failures = 0;  // write() refused (reliable history full)
  std::size_t received = 0;
  double p50_us = 0, p99_us = 0, max_us = 0, span_s = 0;
};

// Parent: starts the subscriber, waits for the match, publishes `frames` frames at `rate_hz`
// (0: as fast as the writer takes them) and reads the subscriber's figures.
Figures run_pub(const std::string& self, int domain, const std::string& pki, const char* pub_role,
                const char* sub_role, int frames, double rate_hz, bool reliable) {
  std::vector<std::string> sub_argv = {self, "sub", "--domain", std::to_string(domain), "--count",
                                       std::to_string(frames), "--timeout", "60"};
  if (reliable) sub_argv.push_back("--reliable");
  if (!pki.empty()) sub_argv.insert(sub_argv.end(), {"--security", pki + "/" + sub_role});
  ts::Process sub(sub_argv);

  runtime::NodeOptions o;
  o.name = "security_bench_pub";
  o.domain_id = domain;
  o.heartbeat_period_s = 0;
  if (!pki.empty()) o.security = pki + "/" + pub_role;
  runtime::Node node(o);
  auto& pub = node.advertise<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), ts::frame_writer_qos(reliable));
  Figures fig;
  const std::uint64_t start = runtime::monotonic_ns();
  while (pub.matched() == 0 && runtime::monotonic_ns() - start < 30'000'000'000ull) node.executor().spin_for(10'000'000);
  if (pub.matched() == 0) {
    fig.error = "no subscriber matched: " + sub.err();
    return fig;
  }
  node.executor().spin_for(1'000'000'000);  // the reader finishes matching the writer
  msg::StereoFrame f;
  f.width_px(ts::kFrameWidthPx);
  f.height_px(ts::kFrameHeightPx);
  f.source("bench");
  f.left().assign(ts::kFrameWidthPx * ts::kFrameHeightPx, 0);
  f.right().assign(ts::kFrameWidthPx * ts::kFrameHeightPx, 0);
  const auto period = std::chrono::nanoseconds(rate_hz > 0 ? static_cast<std::int64_t>(1e9 / rate_hz) : 0);
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    if (rate_hz > 0) {
      std::this_thread::sleep_until(next);
      next += period;
    }
    f.seq(static_cast<std::uint32_t>(i));
    f.left()[static_cast<std::size_t>(i) % f.left().size()] = static_cast<std::uint8_t>(i);
    f.stamp_ns(runtime::realtime_ns());
    pub.publish(f);
  }
  if (reliable) pub.writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(20, 0));
  fig.write_failures = pub.failed();
  if (sub.wait(70) != 0) {
    fig.error = "subscriber failed: " + sub.err();
    return fig;
  }
  std::istringstream in(sub.out());
  std::string line;
  while (std::getline(in, line)) {
    if (std::sscanf(line.c_str(), "received=%zu p50_us=%lf p99_us=%lf max_us=%lf span_s=%lf", &fig.received,
                    &fig.p50_us, &fig.p99_us, &fig.max_us, &fig.span_s) == 5) {
      fig.ok = true;
    }
  }
  if (!fig.ok) fig.error = "no figures from the subscriber: " + sub.out() + sub.err();
  return fig;
}

int run_bench(int domain, int frames_25hz, int frames_fast) {
  char self[4096] = {};
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "security_bench: cannot find its own executable\n");
    return 1;
  }
  const char* env = std::getenv("EF_SOURCE_DIR");
  const std::string root = env != nullptr ? env : EF_DEFAULT_SOURCE_DIR;
  const std::string work = std::filesystem::temp_directory_path() / ("ef_security_bench_" + std::to_string(getpid()));
  const std::string pki = work + "/pki";
  if (ts::run({"/bin/bash", root + "/deploy/security/make-pki.sh", pki, "--days", "1"}, 120) != 0) {
    std::fprintf(stderr, "security_bench: make-pki.sh failed\n");
    return 1;
  }
  std::printf("StereoFrame %dx%d stereo (%d B of pixels), publisher and subscriber in two processes, domain %d\n",
              ts::kFrameWidthPx, ts::kFrameHeightPx, 2 * ts::kFrameWidthPx * ts::kFrameHeightPx, domain);
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    char load[64] = {};
    if (std::fgets(load, sizeof load, f) != nullptr) std::printf("load average at start: %s", load);
    std::fclose(f);
  }
  std::printf("%-10s %-26s %9s %9s %9s %9s %9s %12s %9s\n", "security", "run", "received", "failed", "p50 [us]",
              "p99 [us]", "max [us]", "frames/s", "MB/s");
  int rc = 0;
  for (const bool secured : {false, true}) {
    const std::string dir = secured ? pki : std::string();
    struct Run {
      const char* name;
      int frames;
      double rate_hz;
      bool reliable;
    };
    for (const Run& r : {Run{"25 Hz best-effort", frames_25hz, 25.0, false},
                         Run{"max rate reliable keep-all", frames_fast, 0.0, true}}) {
      const Figures fig = run_pub(self, domain, dir, "air", "ground", r.frames, r.rate_hz, r.reliable);
      if (!fig.ok) {
        std::printf("%-10s %-26s failed: %s\n", secured ? "on" : "off", r.name, fig.error.c_str());
        rc = 1;
        continue;
      }
      const double fps = fig.span_s > 0 ? static_cast<double>(fig.received - 1) / fig.span_s : 0.0;
      std::printf("%-10s %-26s %9zu %9llu %9.1f %9.1f %9.1f %12.1f %9.1f\n", secured ? "on" : "off", r.name,
                  fig.received, static_cast<unsigned long long>(fig.write_failures), fig.p50_us, fig.p99_us, fig.max_us,
                  fps, fps * 2.0 * ts::kFrameWidthPx * ts::kFrameHeightPx * 1e-6);
      std::fflush(stdout);
    }
  }
  std::filesystem::remove_all(work);
  std::printf("(failed: writes refused with the reliable history full; max-rate latency is write-to-take\n"
              " behind a full reliable queue: it measures the queue, not the link; the machine's load shows\n"
              " in p99 and max)\n");
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"security_bench: StereoFrame latency and throughput with and without DDS Security"};
  int domain = 130;
  int frames_25hz = 250;
  int frames_fast = 2000;
  app.add_option("--domain", domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, 232));
  app.add_option("--frames-25hz", frames_25hz, "frames in the 25 Hz run")->capture_default_str()->check(CLI::Range(10, 100000));
  app.add_option("--frames-fast", frames_fast, "frames in the max-rate run")->capture_default_str()->check(CLI::Range(10, 1000000));
  auto sub = std::make_shared<SubArgs>();
  auto* sub_cmd = app.add_subcommand("sub", "(internal) the subscriber child");
  runtime::add_common_options(*sub_cmd, sub->common, false);
  sub_cmd->add_option("--count", sub->count)->required();
  sub_cmd->add_flag("--reliable", sub->reliable);
  sub_cmd->add_option("--timeout", sub->timeout_s);
  return runtime::run_main("security_bench", argc, argv, app, sub->common, [&] {
    if (sub_cmd->parsed()) return run_sub(*sub);
    return run_bench(domain, frames_25hz, frames_fast);
  });
}
