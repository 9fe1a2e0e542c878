// recording_bench: the two recording figures of issue 5, with real processes.
//   1. efctl record (zstd, fastest level) of 24.6 KB stereo frames from `ef_testnode frames-pub
//      --rate 1100 --count 11000` (its timer skips late ticks; the achieved rate is printed) (best-effort sensor QoS): frames sent, recorded, lost (by seq).
//   2. efctl play of that recording at rate 1 into a subscriber: p50/p99 of |actual - scheduled|
//      send time as efctl play measures it, each next to `efctl play --dry-run` (the same schedule
//      without writing: the machine's own floor) run just before it.
// usage: recording_bench [--domain D] [--rate HZ] [--count N] [--keep DIR]
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/mcap/mcap.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace fs = std::filesystem;

namespace {

std::string line_with(const std::string& text, const std::string& key) {
  const auto p = text.find(key);
  if (p == std::string::npos) return "(missing: " + key + ")";
  const auto e = text.find('\n', p);
  return text.substr(p, e == std::string::npos ? std::string::npos : e - p);
}

}  // namespace

int main(int argc, char** argv) {
  int domain = 89;
  std::string rate = "1100", count = "11000";  // ef_testnode's timer skips late ticks: ask a little more
  std::string keep;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--domain") domain = std::atoi(argv[i + 1]);
    else if (k == "--rate") rate = argv[i + 1];
    else if (k == "--count") count = argv[i + 1];
    else if (k == "--keep") keep = argv[i + 1];
  }
  if (std::getenv("EF_BIN_DIR") == nullptr) setenv("EF_BIN_DIR", EF_DEFAULT_BIN_DIR, 1);
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  const fs::path dir = keep.empty() ? fs::temp_directory_path() / ("recording_bench_" + std::to_string(::getpid())) : fs::path(keep);
  fs::create_directories(dir);
  const fs::path file = dir / "frames.mcap";
  const std::string d = std::to_string(domain);

  // 1. Recording.
  ts::Process rec({ts::bin("efctl"), "record", "-o", file.string(), "--domain", d, "--compression", "zstd", "--topics",
                   "hw/stereo_frame"});
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::string pub_out, pub_err;
  const int pub_rc = ts::run({ts::bin("ef_testnode"), "frames-pub", "--domain", d, "--rate", rate, "--count", count}, 300,
                             &pub_out, &pub_err);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  rec.signal(SIGINT);
  const int rec_rc = rec.wait(60);
  unsigned long long sent = 0;
  std::sscanf(pub_out.c_str(), "published=%llu", &sent);

  edgeflight::mcap::Reader reader;
  std::string err;
  std::uint64_t frames = 0, gaps = 0, first_log = 0, last_log = 0;
  std::int64_t last_seq = -1;
  std::string gap_at;  // first missing seq ranges
  if (reader.open(file.string(), err)) {
    reader.read([&](const edgeflight::mcap::MessageView& m) {
      if (m.schema->name != "edgeflight::msg::StereoFrame") return true;  // the recorder's camera RawImages
      const auto v = edgeflight::introspection::decode_cdr(edgeflight::introspection::builtin_registry(), m.schema->name, m.data);
      const auto seq = static_cast<std::int64_t>(v.value.find("seq")->u);
      if (last_seq >= 0 && seq > last_seq + 1) {
        gaps += static_cast<std::uint64_t>(seq - last_seq - 1);
        if (gap_at.size() < 60) {
          char range[64];
          std::snprintf(range, sizeof range, " %lld..%lld", static_cast<long long>(last_seq + 1),
                        static_cast<long long>(seq - 1));
          gap_at.append(range);
        }
      }
      last_seq = seq;
      if (frames++ == 0) first_log = m.log_time_ns;
      last_log = m.log_time_ns;
      return true;
    });
  }
  const double span_s = static_cast<double>(last_log - first_log) * 1e-9;
  const auto info = edgeflight::mcap::info(file.string());
  std::printf("== record: efctl record --compression zstd (level 1) <- ef_testnode frames-pub --rate %s --count %s\n",
              rate.c_str(), count.c_str());
  std::printf("frame size           : %d bytes payload (128x96 x 2 cameras)\n", 2 * 128 * 96);
  std::printf("sent                 : %llu (publisher exit %d)\n", sent, pub_rc);
  std::printf("recorded             : %llu frames, seq gaps %llu, recorder exit %d, file %s\n",
              static_cast<unsigned long long>(frames), static_cast<unsigned long long>(gaps), rec_rc,
              info.status.c_str());
  if (!gap_at.empty()) std::printf("missing seq          :%s\n", gap_at.c_str());
  std::printf("loss                 : %llu (%.4f %%)\n", sent > frames ? sent - frames : 0ull,
              sent > 0 ? 100.0 * static_cast<double>(sent > frames ? sent - frames : 0) / static_cast<double>(sent) : 0.0);
  std::printf("achieved rate        : %.1f Hz over %.2f s (%.1f MB/s of payload)\n",
              span_s > 0 ? static_cast<double>(frames - 1) / span_s : 0.0, span_s,
              span_s > 0 ? static_cast<double>(frames) * 24576.0 / span_s / 1e6 : 0.0);
  std::printf("recorder             : %s\n", line_with(rec.out(), "recorded ").c_str());
  std::printf("recorder images      : %s\n", line_with(rec.out(), "camera images").c_str());

  // 2. Replay timing at rate 1, with normal scheduling and with the sending thread SCHED_FIFO.
  // Each is run twice back to back: --dry-run follows the same schedule without writing, which
  // is the floor this machine's scheduling allows (on a shared VM both vCPUs pause for 5-110 ms
  // several times a second, which no process inside can avoid); then the real play into a
  // subscriber that verifies every byte.
  int play_rc = 0;
  std::printf("== play: efctl play --rate 1 of the recording above (p50 / p99 / max of |actual - scheduled| send time)\n");
  for (const char* prio : {"0", "10"}) {
    const std::string d2 = std::to_string(domain - 1);
    std::string dry_out, dry_err;
    play_rc |= ts::run({ts::bin("efctl"), "play", file.string(), "--domain", d2, "--dry-run", "--settle", "0.5",
                        "--realtime", prio},
                       600, &dry_out, &dry_err);
    // The reader keeps 0.25 s of frames, as play's writer does: a reader of depth 5 held off the
    // CPU for 50 ms loses frames that play sent on time.
    ts::Process sub({ts::bin("ef_testnode"), "frames-sub", "--domain", d2, "--count", "0", "--depth", "250"});
    std::string play_out, play_err;
    play_rc |= ts::run({ts::bin("efctl"), "play", file.string(), "--domain", d2, "--wait-subscribers", "20",
                        "--realtime", prio},
                       600, &play_out, &play_err);
    sub.signal(SIGINT);
    sub.wait(20);
    std::printf("--realtime %-3s dry run : %s\n", prio, line_with(dry_out, "send time error").c_str());
    std::printf("               dry run : %s\n", line_with(dry_out, "write call").c_str());
    std::printf("               play    : %s\n", line_with(play_out, "send time error").c_str());
    std::printf("               play    : %s\n", line_with(play_out, "write call").c_str());
    std::printf("               play    : %s (exit %d)\n", line_with(play_out, "played ").c_str(), play_rc);
    std::printf("               reader  : %s\n", line_with(sub.out(), "received=").c_str());
    if (!play_err.empty()) std::printf("play stderr          : %s\n", play_err.c_str());
  }
  if (keep.empty()) fs::remove_all(dir);
  return rec_rc == 0 && play_rc == 0 ? 0 : 1;
}
