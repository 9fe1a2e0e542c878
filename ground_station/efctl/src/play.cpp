// efctl play: republish a recording with its recorded timing, interleaving and QoS.
//
// Messages are sent in log-time order (the order the recorder received them, across topics), at
// t0 + (log_time - first) / rate on the monotonic clock: sleep until ~200 us before, then spin, so
// the send time error is set by the scheduler's wake-up only rarely. The sending runs on its own
// thread while the main thread spins the node, which is how SIGINT/SIGTERM reach us.
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "progress.hpp"
#include "edgeflight/foxglove/image_channels.hpp"
#include "recording.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/logging.hpp"
#include "edgeflight/runtime/qos.hpp"
#include "tool_node.hpp"

namespace edgeflight::efctl::recording {

namespace dds = eprosima::fastdds::dds;

namespace {

struct PlayArgs {
  runtime::CommonOptions common;
  std::string file;
  double rate = 1.0;
  bool loop = false;
  double start_offset_s = 0.0;
  std::vector<std::string> topics;
  double wait_subscribers_s = 5.0;
  double settle_s = 0.5;
  int realtime_priority = 0;  // SCHED_FIFO priority of the sending thread, 0 = normal scheduling
  bool dry_run = false;       // follow the timing without writing: what this machine's scheduling allows
  bool tolerate_damage = false;
  ProgressMode progress = ProgressMode::kAuto;
};

struct Message {
  std::size_t publisher = 0;
  std::uint64_t log_ns = 0;
  runtime::RawSample sample;
};

// min_depth: history a best-effort writer keeps at least (see run_play).
dds::DataWriterQos qos_from_metadata(const mcap::Metadata& meta, int min_depth) {
  auto find = [&](const char* key, const char* fallback) {
    auto it = meta.find(key);
    return it == meta.end() ? std::string(fallback) : it->second;
  };
  dds::DataWriterQos q = runtime::builtin_writer_qos(runtime::QosPreset::kSensor);
  if (find(kMetaReliability, "best_effort") == "reliable") {
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100'000'000);
  } else {
    // A best-effort write waits up to max_blocking_time for a free shared-memory buffer while a
    // slow reader holds them (100 ms by default), which would hold back every later message; a
    // sample that cannot go out within 2 ms is dropped instead (counted as failed).
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 2'000'000);
  }
  if (find(kMetaDurability, "volatile") == "transient_local") q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  // Without (readable) metadata: the sensor preset's own depth.
  int depth = runtime::summarize(q).depth;
  if (const auto it = meta.find(kMetaHistoryDepth); it != meta.end()) {
    try {
      depth = std::stoi(it->second);
    } catch (const std::exception&) {
      spdlog::warn("play: channel metadata {} '{}' is not a number: using depth {}", kMetaHistoryDepth, it->second,
                   depth);
    }
  }
  // A reliable volatile writer with the preset's depth 1 would replace unacknowledged samples when
  // a burst is replayed faster than it was recorded; only transient-local keeps the recorded depth
  // (it decides what late joiners get).
  if (q.reliability().kind == dds::RELIABLE_RELIABILITY_QOS && q.durability().kind == dds::VOLATILE_DURABILITY_QOS) {
    depth = std::max(depth, 200);
  }
  if (q.reliability().kind == dds::BEST_EFFORT_RELIABILITY_QOS) depth = std::max(depth, min_depth);
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = std::clamp(depth, 1, 10000);
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return q;
}

void sleep_until_ns(std::uint64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / 1'000'000'000ull), static_cast<long>(t_ns % 1'000'000'000ull)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

int run_play(const PlayArgs& a) {
  mcap::Reader reader;
  if (!open_recording(reader, a.file, "play")) return 1;
  ToolNode tool(a.common, "efctl_play");
  struct Channel {
    std::string topic, type;
    std::uint32_t max_bytes = 0;
    mcap::Metadata metadata;
    std::uint64_t count = 0, first_ns = UINT64_MAX, last_ns = 0;
  };
  std::vector<Channel> channels;
  std::map<std::uint16_t, std::size_t> pub_of_channel;
  std::vector<Message> messages;
  std::uint64_t first_ns = UINT64_MAX;
  const mcap::ReadReport read = read_messages(reader, [&](const mcap::MessageView& m) {
    if (m.channel == nullptr || m.schema == nullptr || m.data.size() < 4) return true;
    if (!topic_matches(a.topics, m.channel->topic, a.common.vehicle)) return true;
    if (m.channel->metadata.count(foxglove::kMetaDerivedFrom) != 0) return true;  // made by the recorder, never on the wire
    auto it = pub_of_channel.find(m.channel->id);
    if (it == pub_of_channel.end()) {
      auto type_it = m.channel->metadata.find(kMetaDdsType);
      Channel c;
      c.topic = m.channel->topic;
      c.type = type_it != m.channel->metadata.end() ? type_it->second : m.schema->name;
      const auto* known = runtime::find_known_type(c.type);
      c.max_bytes = known != nullptr ? known->max_serialized_bytes : 1u << 20;
      c.metadata = m.channel->metadata;
      channels.push_back(std::move(c));
      it = pub_of_channel.emplace(m.channel->id, channels.size() - 1).first;
    }
    Channel& c = channels[it->second];
    ++c.count;
    c.first_ns = std::min(c.first_ns, m.log_time_ns);
    c.last_ns = std::max(c.last_ns, m.log_time_ns);
    first_ns = std::min(first_ns, m.log_time_ns);
    Message msg;
    msg.publisher = it->second;
    msg.log_ns = m.log_time_ns;
    msg.sample.bytes.assign(m.data.begin(), m.data.end());
    messages.push_back(std::move(msg));
    return true;
  }, "play", a.file);
  // Damage is told before anything is sent: a replay that lacks part of the flight is not taken
  // for the flight unless the user says so.
  const int read_rc = read_status(read, "play", a.file, a.tolerate_damage);
  if (read_rc != 0) return read_rc;
  // A best-effort writer keeps a quarter of a second of its topic (at the recorded rate, within
  // 64 MiB of samples of the type's maximum size): a reader that the machine holds off the CPU for
  // a moment, and the burst play sends after a stall of its own, would otherwise overrun the
  // writer's few data-sharing buffers and lose samples the recording has.
  std::vector<runtime::Publisher<runtime::RawSample>*> pubs;
  for (const Channel& c : channels) {
    const double span_s = static_cast<double>(c.last_ns - c.first_ns) * 1e-9;
    const double rate_hz = span_s > 0.0 ? static_cast<double>(c.count - 1) / span_s : 1.0;
    const int by_rate = static_cast<int>(std::ceil(rate_hz * 0.25 * std::max(a.rate, 1.0)));
    const int by_memory = static_cast<int>(std::max<std::uint64_t>(1, (64ull << 20) / std::max<std::uint32_t>(c.max_bytes, 1)));
    pubs.push_back(&tool.node().advertise_raw(c.topic, c.type, c.max_bytes,
                                              qos_from_metadata(c.metadata, std::clamp(by_rate, 1, std::min(by_memory, 10000)))));
  }
  const std::uint64_t start_ns = first_ns + static_cast<std::uint64_t>(a.start_offset_s * 1e9);
  messages.erase(std::remove_if(messages.begin(), messages.end(), [&](const Message& m) { return m.log_ns < start_ns; }),
                 messages.end());
  if (messages.empty()) {
    std::cerr << "efctl play: no messages to play in " << a.file << "\n";
    return 1;
  }

  std::atomic<bool> done{false};
  std::vector<double> errors_us;
  errors_us.reserve(messages.size());
  std::vector<double> write_us;  // time inside DataWriter::write, to tell blocking writes from late wake-ups
  write_us.reserve(messages.size());
  std::uint64_t sent = 0, failed = 0, loops = 0;
  // What the status line reads from the main thread while the sender runs.
  std::atomic<std::uint64_t> sent_now{0}, failed_now{0}, loops_now{0}, position_ns{0};
  // Before the sender starts: the status line swaps the logger's sinks, and the sender logs.
  StatusLine status(a.progress);
  std::thread sender([&] {
    auto& ex = tool.node().executor();
    if (a.realtime_priority > 0) {
      // Opt-in: on a busy machine a normal thread can be kept off the CPU for tens of ms, and
      // every message due meanwhile goes out late. The spin before each message is short (200 us).
      sched_param sp{};
      sp.sched_priority = a.realtime_priority;
      if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); rc != 0) {
        spdlog::warn("play: SCHED_FIFO priority {} refused ({}): normal scheduling", a.realtime_priority,
                     std::strerror(rc));
      }
    }
    // Wait for a reader on every topic (up to the limit), then a little longer: a writer sees the
    // match before the reader has finished matching the writer.
    const std::uint64_t wait_end = runtime::monotonic_ns() + static_cast<std::uint64_t>(a.wait_subscribers_s * 1e9);
    while (!a.dry_run && runtime::monotonic_ns() < wait_end && !ex.stopping()) {
      if (std::all_of(pubs.begin(), pubs.end(), [](auto* p) { return p->matched() > 0; })) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    for (auto* p : pubs) {
      if (!a.dry_run && p->matched() == 0) spdlog::warn("play: no subscriber on {}", p->topic_name());
    }
    sleep_until_ns(runtime::monotonic_ns() + static_cast<std::uint64_t>(a.settle_s * 1e9));
    constexpr std::uint64_t kSpinNs = 200'000;
    const std::uint64_t base_log = messages.front().log_ns;
    const std::uint64_t span = messages.back().log_ns - base_log;
    std::uint64_t t0 = runtime::monotonic_ns();
    do {
      for (const auto& m : messages) {
        if (ex.stopping()) break;
        const auto due = t0 + static_cast<std::uint64_t>(static_cast<double>(m.log_ns - base_log) / a.rate);
        std::uint64_t now = runtime::monotonic_ns();
        if (due > now + kSpinNs) sleep_until_ns(due - kSpinNs);
        while ((now = runtime::monotonic_ns()) < due) {
        }
        errors_us.push_back(static_cast<double>(now - due) * 1e-3);
        if (a.dry_run || pubs[m.publisher]->publish(m.sample)) sent_now.store(++sent, std::memory_order_relaxed);
        else failed_now.store(++failed, std::memory_order_relaxed);
        position_ns.store(m.log_ns - first_ns, std::memory_order_relaxed);
        write_us.push_back(static_cast<double>(runtime::monotonic_ns() - now) * 1e-3);
      }
      loops_now.store(++loops, std::memory_order_relaxed);
      // The next loop starts one mean message interval after the last message.
      t0 += static_cast<std::uint64_t>(static_cast<double>(span) / a.rate) +
            static_cast<std::uint64_t>(static_cast<double>(span) / a.rate / static_cast<double>(messages.size()));
    } while (a.loop && !ex.stopping());
    // Reliable readers get the tail before the writers go away.
    for (auto* p : pubs) p->writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    done = true;
    tool.node().request_stop();
  });
  if (status.enabled()) {
    tool.node().executor().add_timer(500'000'000, [&] {
      PlayProgress p;
      p.position_s = static_cast<double>(position_ns.load(std::memory_order_relaxed)) * 1e-9;
      p.duration_s = static_cast<double>(messages.back().log_ns - first_ns) * 1e-9;
      p.rate = a.rate;
      p.sent = sent_now.load(std::memory_order_relaxed);
      p.total = messages.size();
      p.failed = failed_now.load(std::memory_order_relaxed);
      p.loop = loops_now.load(std::memory_order_relaxed);
      p.looping = a.loop;
      status.show(format_play_progress(p));
    });
  }
  tool.node().spin();
  tool.node().request_stop();
  sender.join();
  status.finish();

  std::printf("%s %llu messages on %zu topics from %s (%llu failed, %llu loop(s), rate %g)\n",
              a.dry_run ? "dry run, not written:" : "played", static_cast<unsigned long long>(sent), pubs.size(), a.file.c_str(),
              static_cast<unsigned long long>(failed), static_cast<unsigned long long>(loops), a.rate);
  std::printf("send time error |actual - scheduled|: p50 %.1f us  p99 %.1f us  max %.1f us\n",
              percentile(errors_us, 50), percentile(errors_us, 99),
              errors_us.empty() ? 0.0 : *std::max_element(errors_us.begin(), errors_us.end()));
  std::printf("write call duration: p50 %.1f us  p99 %.1f us  max %.1f us; %zu messages sent > 1 ms late\n",
              percentile(write_us, 50), percentile(write_us, 99),
              write_us.empty() ? 0.0 : *std::max_element(write_us.begin(), write_us.end()),
              static_cast<std::size_t>(std::count_if(errors_us.begin(), errors_us.end(), [](double e) { return e > 1000.0; })));
  std::fflush(stdout);
  return done && failed == 0 ? 0 : (done ? 1 : 0);
}

}  // namespace

void add_play_command(CLI::App& app) {
  auto a = std::make_shared<PlayArgs>();
  auto* c = add_tool_subcommand(app, "play", "republish an MCAP recording with its recorded timing and QoS", a->common);
  c->add_option("file", a->file, "MCAP file")->required();
  c->add_option("--rate", a->rate, "speed factor (2 = twice as fast)")->capture_default_str()
      ->check(CLI::Range(0.001, 1000.0));
  c->add_flag("--loop", a->loop, "start again at the end (until Ctrl-C)");
  c->add_option("--start-offset", a->start_offset_s, "skip the first S seconds of log time")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--topics", a->topics, "glob patterns of topics to play (default: all)");
  c->add_option("--wait-subscribers", a->wait_subscribers_s, "seconds to wait for a reader on every topic")
      ->capture_default_str()->check(CLI::Range(0.0, 600.0));
  c->add_option("--settle", a->settle_s, "seconds to wait after matching, before the first message")
      ->capture_default_str()->check(CLI::Range(0.0, 60.0));
  c->add_flag("--tolerate-damage", a->tolerate_damage, "play what is readable even when damaged chunks were skipped");
  c->add_flag("--dry-run", a->dry_run, "follow the recorded timing without writing (the timing this machine allows)");
  c->add_option("--realtime", a->realtime_priority, "SCHED_FIFO priority of the sending thread (0 = off)")
      ->capture_default_str()->check(CLI::Range(0, 99));
  add_progress_flags(c, a->progress);
  c->final_callback([a] { exit_status() = run_logged(a->common, "play", [a] { return run_play(*a); }); });
}

}  // namespace edgeflight::efctl::recording
