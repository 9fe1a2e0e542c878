// efctl record --split-size / --split-duration / --exclude and the live status line of record and
// play, against a real publisher in another process (DDS domains 160-169): every split file is a
// complete MCAP of its own, together they hold each published sample exactly once, and the status
// line shows on a terminal (a pseudo-terminal made by python3's pty module) and nowhere else.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/mcap/mcap.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace fs = std::filesystem;
namespace mc = edgeflight::mcap;
namespace intro = edgeflight::introspection;

namespace {

int domain() { return ts::unique_domain(160); }

struct Sample {
  std::uint32_t recorder_seq = 0;  // the MCAP message sequence (the recorder's count per topic)
  std::uint32_t sample_seq = 0;    // the published sample's own seq field
  std::uint64_t log_ns = 0;
};

struct FileContent {
  bool complete = false;
  bool every_message_typed = true;  // each message came with its channel's schema
  std::map<std::string, std::vector<Sample>> by_topic;
  std::uint64_t first_log_ns = UINT64_MAX, last_log_ns = 0;
};

FileContent read_file(const fs::path& p) {
  FileContent out;
  mc::Reader r;
  std::string err;
  if (!r.open(p.string(), err)) {
    ADD_FAILURE() << p << ": " << err;
    return out;
  }
  const auto report = r.read([&](const mc::MessageView& m) {
    if (m.schema == nullptr) {
      out.every_message_typed = false;
      return true;
    }
    const auto d = intro::decode_cdr(intro::builtin_registry(), m.schema->name, m.data);
    const auto* seq = d.ok ? d.value.find("seq") : nullptr;
    out.by_topic[m.channel->topic].push_back(
        {m.sequence, seq != nullptr ? static_cast<std::uint32_t>(seq->u) : UINT32_MAX, m.log_time_ns});
    out.first_log_ns = std::min(out.first_log_ns, m.log_time_ns);
    out.last_log_ns = std::max(out.last_log_ns, m.log_time_ns);
    return true;
  });
  out.complete = report.complete && !report.data_lost();
  return out;
}

// topic -> sample seqs the publisher logged as sent.
std::map<std::string, std::set<std::uint32_t>> read_sent(const fs::path& log) {
  std::map<std::string, std::set<std::uint32_t>> out;
  std::ifstream in(log);
  std::string line;
  const std::regex re("^\\{\"topic\":\"([^\"]+)\",\"seq\":([0-9]+),");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, re)) out[m[1]].insert(static_cast<std::uint32_t>(std::stoul(m[2])));
  }
  return out;
}

std::vector<std::string> status_lines(const std::string& text, const std::string& prefix);

// Waits until `text()` shows a status line: the recorder runs, so it will match the publisher
// within the second the publisher waits after its first match (a volatile reader that matches
// later misses the first samples).
template <typename Text>
bool wait_for_status(const Text& text, const std::string& prefix) {
  for (int i = 0; i < 300; ++i) {
    if (!status_lines(text(), prefix).empty()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

class RecordingSplitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("recording_split_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure() && std::getenv("EF_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir_);
  }

  static std::vector<std::string> efctl(int dom, std::vector<std::string> args) {
    args.insert(args.begin(), ts::bin("efctl"));
    args.insert(args.end(), {"--domain", std::to_string(dom)});
    return args;
  }

  // A recorder whose status lines (--progress) tell when it runs; the caller stops it.
  static std::unique_ptr<ts::Process> recorder(int dom, std::vector<std::string> args) {
    args.insert(args.begin(), "record");
    args.insert(args.end(), {"--log-level", "warn", "--progress"});
    return std::make_unique<ts::Process>(efctl(dom, args));
  }
  static bool running(ts::Process& p) {
    return wait_for_status([&] { return p.err(); }, "record ");
  }

  // Runs the logged publisher to its end (reliable keep-all: a recorder that matched gets everything;
  // 3 s after the first match for every recorder to discover and match the topics on a loaded machine).
  void publish(int dom, int frames, double rate_hz) {
    ts::Process pub({ts::bin("recording_test_pub"), "--domain", std::to_string(dom), "--log", (dir_ / "sent.jsonl").string(),
                     "--frames", std::to_string(frames), "--rate", std::to_string(rate_hz), "--imu-per-frame", "4",
                     "--settle", "3"});
    ASSERT_EQ(pub.wait(180), 0) << pub.err();
    ASSERT_NE(pub.out().find("failed=0"), std::string::npos) << pub.out();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }

  // The files of a split recording, in name order, after checking nothing else was written.
  std::vector<fs::path> split_files(const std::string& stem) {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const auto name = e.path().filename().string();
      if (name.rfind(stem, 0) == 0 && e.path().extension() == ".mcap") out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    for (std::size_t i = 0; i < out.size(); ++i) {
      char want[64];
      std::snprintf(want, sizeof want, "%s_%03zu.mcap", stem.c_str(), i);
      EXPECT_EQ(out[i].filename().string(), want);
    }
    return out;
  }

  // Every file complete for efctl info and the reader, typed, and the union exactly what was sent:
  // per topic each published seq once, the recorder's sequence contiguous across the files and each
  // file's after the previous one's (within a file the reader orders by log time, which is the
  // reception time: two samples can swap there).
  void expect_union_is_what_was_sent(const std::vector<fs::path>& files) {
    std::map<std::string, std::vector<Sample>> all;
    std::map<std::string, std::uint32_t> max_before;  // the highest recorder seq in earlier files
    for (const auto& f : files) {
      std::string out, err;
      EXPECT_EQ(ts::run({ts::bin("efctl"), "info", f.string()}, 60, &out, &err), 0) << f << ": " << err;
      EXPECT_NE(out.find("status:      complete"), std::string::npos) << f << ":\n" << out;
      const auto c = read_file(f);
      EXPECT_TRUE(c.complete) << f;
      {
        // Each file stands alone: it carries the recorder's own metadata record, not only the first.
        mc::Reader reader;
        std::string open_error;
        ASSERT_TRUE(reader.open(f.string(), open_error)) << f << ": " << open_error;
        const auto records = reader.records();
        EXPECT_TRUE(std::any_of(records.metadata.begin(), records.metadata.end(),
                                [](const mc::MetadataRecord& m) { return m.name == "edgeflight"; }))
            << f << ": no 'edgeflight' metadata record";
      }
      EXPECT_TRUE(c.every_message_typed) << f;
      for (const auto& [topic, samples] : c.by_topic) {
        auto [lo, hi] = std::minmax_element(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) {
          return a.recorder_seq < b.recorder_seq;
        });
        if (max_before.count(topic) != 0) EXPECT_GT(lo->recorder_seq, max_before[topic]) << f << " " << topic;
        max_before[topic] = hi->recorder_seq;
        all[topic].insert(all[topic].end(), samples.begin(), samples.end());
      }
    }
    for (auto& [topic, samples] : all) {
      std::sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.recorder_seq < b.recorder_seq; });
    }
    const auto sent = read_sent(dir_ / "sent.jsonl");
    ASSERT_EQ(sent.size(), 3u);
    for (const auto& [topic, seqs] : sent) {
      const auto& got = all[topic];
      EXPECT_EQ(got.size(), seqs.size()) << topic;
      std::set<std::uint32_t> got_seqs;
      for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].recorder_seq, i) << topic << ": the recorder's sequence jumps at message " << i;
        EXPECT_TRUE(got_seqs.insert(got[i].sample_seq).second) << topic << ": seq " << got[i].sample_seq << " twice";
      }
      EXPECT_EQ(got_seqs, seqs) << topic;
    }
  }

  fs::path dir_;
};

TEST_F(RecordingSplitTest, SplitBySizeAndByDurationKeepEveryMessageOnce) {
  const int dom = domain();
  // 24 KiB of incompressible image per frame at 50 Hz: ~1.3 MiB/s, ~7 MiB in all.
  auto size_rec = recorder(dom, {"-o", (dir_ / "size.mcap").string(), "--split-size", "1", "--exclude", "edgeflight/heartbeat"});
  auto time_rec = recorder(dom, {"-o", (dir_ / "time.mcap").string(), "--split-duration", "1", "--exclude", "edgeflight/*"});
  auto& by_size = *size_rec;
  auto& by_time = *time_rec;
  ASSERT_TRUE(running(by_size)) << by_size.err();
  ASSERT_TRUE(running(by_time)) << by_time.err();
  ASSERT_NO_FATAL_FAILURE(publish(dom, 250, 50));
  by_size.signal(SIGINT);
  by_time.signal(SIGINT);
  ASSERT_EQ(by_size.wait(60), 0) << by_size.err();
  ASSERT_EQ(by_time.wait(60), 0) << by_time.err();
  EXPECT_FALSE(fs::exists(dir_ / "size.mcap"));

  const auto sized = split_files("size");
  EXPECT_GE(sized.size(), 5u);
  EXPECT_NE(by_size.out().find("(" + std::to_string(sized.size()) + " files)"), std::string::npos) << by_size.out();
  for (const auto& f : sized) {
    // What a split may add to the limit: the file's summary (schemas, channels, chunk index) and
    // the two camera images (24 KiB) of the frame it ends with.
    EXPECT_LE(fs::file_size(f), (1u << 20) + (40u << 10)) << f;
  }
  // Every file but the last one is filled up to near the limit (not split long before it).
  for (std::size_t i = 0; i + 1 < sized.size(); ++i) EXPECT_GE(fs::file_size(sized[i]), (1u << 20) * 85 / 100) << sized[i];
  expect_union_is_what_was_sent(sized);

  const auto timed = split_files("time");
  EXPECT_GE(timed.size(), 4u);
  std::uint64_t previous_first_ns = 0;
  for (std::size_t i = 0; i < timed.size(); ++i) {
    const auto c = read_file(timed[i]);
    EXPECT_LT(c.last_log_ns - c.first_log_ns, 1'000'000'000u) << timed[i];
    // Not split before its time: a file starts with the first message a second after the previous
    // file's first one.
    // (10 ms for reception times of different topics out of order.)
    if (i > 0) EXPECT_GE(c.first_log_ns - previous_first_ns, 990'000'000u) << timed[i];
    previous_first_ns = c.first_log_ns;
  }
  expect_union_is_what_was_sent(timed);
}

TEST_F(RecordingSplitTest, ExcludeRemovesExactlyTheExcludedTopics) {
  const int dom = domain();
  auto no_imu_rec = recorder(dom, {"-o", (dir_ / "no_imu.mcap").string(), "--exclude", "hw/imu"});
  // --exclude is applied after --topics, with or without the vehicle prefix, and repeatable.
  auto imu_rec = recorder(dom, {"-o", (dir_ / "imu.mcap").string(), "--topics", "hw/*", "control/*", "--exclude",
                                "*/stereo_frame", "--exclude", "pocket1/control/*"});
  auto& no_imu = *no_imu_rec;
  auto& imu_only = *imu_rec;
  ASSERT_TRUE(running(no_imu)) << no_imu.err();
  ASSERT_TRUE(running(imu_only)) << imu_only.err();
  ASSERT_NO_FATAL_FAILURE(publish(dom, 40, 40));
  no_imu.signal(SIGINT);
  imu_only.signal(SIGINT);
  ASSERT_EQ(no_imu.wait(60), 0) << no_imu.err();
  ASSERT_EQ(imu_only.wait(60), 0) << imu_only.err();

  // Topics and the message count of `counted`.
  auto topics_and_count = [](const FileContent& c, const std::string& counted) {
    std::set<std::string> topics;
    for (const auto& [t, s] : c.by_topic) topics.insert(t);
    const auto it = c.by_topic.find(counted);
    return std::make_pair(topics, it == c.by_topic.end() ? std::size_t{0} : it->second.size());
  };
  const auto [all_but_imu, frames] = topics_and_count(read_file(dir_ / "no_imu.mcap"), "pocket1/hw/stereo_frame");
  // The publisher's three topics but the IMU, the heartbeat and node info every process sends, and
  // the camera images derived from the frames.
  EXPECT_EQ(all_but_imu,
            (std::set<std::string>{"pocket1/hw/stereo_frame", "pocket1/hw/stereo_frame/left",
                                   "pocket1/hw/stereo_frame/right", "pocket1/control/status", "edgeflight/heartbeat",
                                   "edgeflight/node_info"}));
  EXPECT_EQ(frames, 40u);
  const auto [only_imu, imu] = topics_and_count(read_file(dir_ / "imu.mcap"), "pocket1/hw/imu");
  EXPECT_EQ(only_imu, (std::set<std::string>{"pocket1/hw/imu"}));
  EXPECT_EQ(imu, 160u);
}

// The status lines of a capture: the text between carriage returns / newlines that starts with
// `prefix` (a terminal's line is redrawn after "\r", the pty turns "\n" into "\r\n").
std::vector<std::string> status_lines(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::string cur;
  for (const char ch : text + "\n") {
    if (ch == '\r' || ch == '\n') {
      const auto esc = cur.find("\x1b[K");
      if (esc != std::string::npos) cur.erase(esc);
      if (cur.rfind(prefix, 0) == 0) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  return out;
}

// argv run on a pseudo-terminal (python3's pty module): what the terminal shows is our child's
// stdout, its exit status the command's. (script(1) from util-linux would do the same, but with
// its stdin at end of file a recorder under it at times stopped receiving samples.)
std::vector<std::string> on_terminal(const std::vector<std::string>& argv) {
  static const char* const kRunner = R"(
import os, pty, sys
pid, fd = pty.fork()
if pid == 0:
    os.execv(sys.argv[1], sys.argv[1:])
while True:
    try:
        b = os.read(fd, 65536)
    except OSError:
        break
    if not b:
        break
    sys.stdout.buffer.write(b)
    sys.stdout.buffer.flush()
sys.exit(os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]))
)";
  std::vector<std::string> out = {"/usr/bin/python3", "-c", kRunner};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}


TEST_F(RecordingSplitTest, StatusLineOnATerminalOnlyUnlessAsked) {
  const int dom = domain();
  const fs::path file = dir_ / "tty.mcap";
  ts::Process tty(on_terminal(efctl(dom, {"record", "-o", file.string(), "--duration", "14", "--log-level", "warn"})));
  // Beside it: stderr a file (quiet), the same with --progress (one line per update).
  ts::Process quiet(efctl(dom, {"record", "-o", (dir_ / "quiet.mcap").string(), "--duration", "14", "--log-level", "warn"}));
  // (--no-images: its file is played below, and play leaves the derived camera channels out.)
  ts::Process asked(efctl(dom, {"record", "-o", (dir_ / "asked.mcap").string(), "--duration", "14", "--no-images", "--log-level", "warn",
                                "--progress"}));
  ASSERT_TRUE(wait_for_status([&] { return tty.out(); }, "record ")) << tty.out();
  ASSERT_TRUE(wait_for_status([&] { return asked.err(); }, "record ")) << asked.err();
  ASSERT_NO_FATAL_FAILURE(publish(dom, 100, 50));
  ASSERT_EQ(tty.wait(60), 0) << tty.out();
  const std::string shown = tty.out();
  ASSERT_EQ(quiet.wait(60), 0) << quiet.err();
  ASSERT_EQ(asked.wait(60), 0) << asked.err();

  // Each line well formed, its clock running, its counts those the recorder's summary ends with.
  struct Seen {
    long messages = 0, rate = 0, topics = 0;
    double mib = 0;
  };
  const std::regex re("^record ([0-9]+):([0-9]{2})  topics ([0-9]+)  msgs ([0-9]+)  ([0-9.]+) MiB  ([0-9]+) msg/s  "
                      "drops ([0-9]+) \\(dds ([0-9]+), queue ([0-9]+)\\)$");
  const std::regex summary_re("recorded ([0-9]+) messages on ([0-9]+) topics to [^ ]+ \\(([0-9]+) taken, ([0-9]+) lost in "
                              "DDS, ([0-9]+) dropped by a full queue, max queue [0-9]+; ([0-9.]+) MiB in ");
  auto check = [&](const std::vector<std::string>& lines, const std::string& summary, const fs::path& f) {
    Seen seen;
    std::smatch sm;
    EXPECT_TRUE(std::regex_search(summary, sm, summary_re)) << summary;
    if (sm.empty()) return seen;
    long last_elapsed = -1;
    for (const auto& l : lines) {
      std::smatch m;
      EXPECT_TRUE(std::regex_match(l, m, re)) << "'" << l << "'";
      if (m.empty()) continue;
      const long elapsed = std::stol(m[1]) * 60 + std::stol(m[2]);
      EXPECT_GE(elapsed, last_elapsed) << l;
      EXPECT_LE(elapsed, 15) << l;
      last_elapsed = elapsed;
      seen.topics = std::max(seen.topics, std::stol(m[3]));
      seen.messages = std::max(seen.messages, std::stol(m[4]));
      seen.mib = std::max(seen.mib, std::stod(m[5]));
      seen.rate = std::max(seen.rate, std::stol(m[6]));
      // Drops: lost in DDS and dropped by the queue, never more than the summary counts at the end
      // (a reliable keep-last writer such as the heartbeat's may replace a sample: DDS reports it lost).
      EXPECT_EQ(std::stol(m[7]), std::stol(m[8]) + std::stol(m[9])) << l;
      EXPECT_LE(std::stol(m[8]), std::stol(sm[4])) << l;
      EXPECT_LE(std::stol(m[9]), std::stol(sm[5])) << l;
    }
    // The publisher was done seconds before the recorder: the last lines show the final counts.
    EXPECT_EQ(seen.messages, std::stol(sm[1])) << summary;
    EXPECT_EQ(seen.topics, std::stol(sm[2])) << summary;
    EXPECT_NEAR(seen.mib, static_cast<double>(fs::file_size(f)) / 1048576.0, 0.11) << summary;
    EXPECT_LE(seen.rate, 1000) << summary;
    if (seen.messages > 100) EXPECT_GE(seen.rate, 20) << summary;
    return seen;
  };
  const auto lines = status_lines(shown, "record ");
  EXPECT_GE(lines.size(), 16u) << "about two lines a second over 14 s:\n" << shown;
  check(lines, shown, file);
  // The summary is still there, after the status line was erased.
  EXPECT_NE(shown.find("\r\x1b[Krecorded "), std::string::npos) << shown;

  // Not a terminal, --progress: one line per update, no redraw; the counts are what was published:
  // 100 frames of 24 KiB, 400 IMU samples, the state sample and a few heartbeats and node infos on
  // 5 topics.
  const auto asked_lines = status_lines(asked.err(), "record ");
  EXPECT_GE(asked_lines.size(), 16u) << asked.err();
  EXPECT_EQ(asked.err().find('\r'), std::string::npos) << "not a terminal: no redraw";
  const Seen asked_seen = check(asked_lines, asked.out(), dir_ / "asked.mcap");
  EXPECT_GE(asked_seen.messages, 501);
  EXPECT_LE(asked_seen.messages, 540);
  EXPECT_EQ(asked_seen.topics, 5);
  EXPECT_GT(asked_seen.mib, 2.0);
  EXPECT_LT(asked_seen.mib, 3.0);
  EXPECT_GE(asked_seen.rate, 100);  // ~250 messages a second while the publisher runs

  // Not a terminal, no --progress: the summary alone.
  EXPECT_EQ(quiet.err(), "");
  const std::string quiet_out = quiet.out();
  EXPECT_EQ(quiet_out.rfind("recorded ", 0), 0u) << quiet_out;
  EXPECT_EQ(quiet_out.find("msg/s"), std::string::npos) << quiet_out;

  // play: position / duration, rate and messages sent; --no-progress silences the terminal.
  // The recording of the recorder that is not on a terminal: on this loaded machine the one on the
  // pseudo-terminal at times stops receiving partway (seen with script(1) and with python's pty).
  const fs::path recorded = dir_ / "asked.mcap";
  std::size_t n = 0;
  for (const auto& [t, s] : read_file(recorded).by_topic) n += s.size();
  const std::string total = std::to_string(n);
  std::string played, silent;
  ASSERT_EQ(ts::run(on_terminal(efctl(domain(), {"play", recorded.string(), "--rate", "2", "--wait-subscribers", "0",
                                                 "--settle", "0", "--log-level", "warn"})),
                    90, &played),
            0)
      << played;
  const auto play_lines = status_lines(played, "play ");
  ASSERT_GE(play_lines.size(), 2u) << played;
  const std::regex pre("^play 0:([0-9.]+) / 0:([0-9.]+) \\(([0-9]+)%\\)  rate x2  sent ([0-9]+)/([0-9]+)$");
  double last_pos = -1;
  for (const auto& l : play_lines) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(l, m, pre)) << "'" << l << "'";
    const double pos = std::stod(m[1]), dur = std::stod(m[2]);
    EXPECT_GE(pos, last_pos) << l;
    last_pos = pos;
    EXPECT_LE(pos, dur) << l;
    EXPECT_GT(dur, 1.5) << l;  // 100 frames at 50 Hz
    EXPECT_LT(dur, 14.0) << l;
    EXPECT_EQ(m[5].str(), total) << l;
    EXPECT_LE(std::stoul(m[4]), std::stoul(m[5])) << l;
  }
  EXPECT_NE(played.find("played " + total + " messages"), std::string::npos) << played;

  ASSERT_EQ(ts::run(on_terminal(efctl(domain(), {"play", recorded.string(), "--rate", "4", "--wait-subscribers", "0",
                                                 "--settle", "0", "--log-level", "warn", "--no-progress"})),
                    90, &silent),
            0)
      << silent;
  EXPECT_TRUE(status_lines(silent, "play ").empty()) << silent;
  EXPECT_NE(silent.find("played " + total + " messages"), std::string::npos) << silent;
}

}  // namespace
