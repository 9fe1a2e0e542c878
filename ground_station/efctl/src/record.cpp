// efctl record / info / recover.
//
// record: one raw subscription per EdgeFlight topic discovered on the domain (re-checked every
// 200 ms, so topics that appear later are picked up). Samples arrive on the executor thread, are
// copied into a queue and written by a writer thread, so chunk compression never delays taking
// samples out of DDS (best-effort readers lose samples when their history overflows).
#include <fnmatch.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "commands.hpp"
#include "edgeflight/foxglove/image_channels.hpp"
#include "edgeflight/introspection/type_model.hpp"
#include "progress.hpp"
#include "record_split.hpp"
#include "record_metadata.hpp"
#include "recording.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/logging.hpp"
#include "edgeflight/runtime/qos.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/runtime/ros2_names.hpp"
#include "tool_node.hpp"

namespace edgeflight::efctl {

void add_recording_commands(CLI::App& app) {
  recording::add_record_commands(app);
  recording::add_play_command(app);
  recording::add_export_command(app);
  recording::add_report_command(app);
}

namespace recording {

namespace dds = eprosima::fastdds::dds;

int run_logged(const runtime::CommonOptions& common, const char* command, const std::function<int()>& body) {
  try {
    runtime::setup_logging("efctl", common.log_level);
    return body();
  } catch (const std::exception& e) {
    std::cerr << "efctl " << command << ": " << e.what() << "\n";
    return 1;
  }
}

bool topic_matches(const std::vector<std::string>& patterns, const std::string& topic, const std::string& vehicle) {
  if (patterns.empty()) return true;
  const std::string prefix = vehicle + "/";
  const std::string bare = topic.rfind(prefix, 0) == 0 ? topic.substr(prefix.size()) : topic;
  for (const auto& p : patterns) {
    if (fnmatch(p.c_str(), topic.c_str(), 0) == 0 || fnmatch(p.c_str(), bare.c_str(), 0) == 0) return true;
  }
  return false;
}

bool topic_is(const std::string& wanted, const std::string& topic) {
  if (wanted == topic) return true;
  const auto slash = topic.find('/');
  return slash != std::string::npos && topic.compare(slash + 1, std::string::npos, wanted) == 0;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double idx = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(idx));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

bool open_recording(mcap::Reader& reader, const std::string& file, const char* command) {
  std::string error;
  if (reader.open(file, error)) return true;
  std::cerr << "efctl " << command << ": " << file << ": " << error << "\n";
  return false;
}

mcap::ReadReport read_messages(const mcap::Reader& reader, const mcap::MessageCallback& cb, const char* command,
                               const std::string& file) {
  mcap::ReadOptions o;
  o.on_problem = [&](const std::string& p) { std::cerr << "efctl " << command << ": " << file << ": warning: " << p << "\n"; };
  return reader.read(cb, o);
}

namespace {

std::string loss_line(const mcap::ReadReport& r) {
  std::string s = "messages: read " + std::to_string(r.messages) + ", lost " + std::to_string(r.lost_messages);
  if (r.lost_uncounted) s += " (+ an unknown number)";
  s += "; damaged chunks " + std::to_string(r.damaged_chunks);
  if (!r.complete) s += "; the file is unfinished";
  return s;
}

}  // namespace

int read_status(const mcap::ReadReport& r, const char* command, const std::string& file, bool tolerate_damage,
                bool unfinished_is_loss) {
  std::cerr << "efctl " << command << ": " << file << ": " << loss_line(r) << "\n";
  if (!r.ok) return 1;
  if (r.messages == 0) {
    std::cerr << "efctl " << command << ": " << file << ": no readable message"
              << (r.problems.empty() ? "" : " (" + r.problems.front() + ")") << "\n";
    return 1;
  }
  // An unfinished file ends where the recorder stopped: what it held in memory then, and what a
  // cut copy lost, leaves no trace, so a reader of it cannot say it has the whole recording.
  const bool lost = r.data_lost() || (unfinished_is_loss && !r.complete);
  if (lost && !tolerate_damage) {
    std::cerr << "efctl " << command << ": " << file << ": "
              << (r.data_lost() ? "data was lost" : "the recording is unfinished (`efctl recover` makes it whole)")
              << " (exit status " << kExitDataLost << "; --tolerate-damage accepts it)\n";
    return kExitDataLost;
  }
  return 0;
}

namespace {

// ---------------------------------------------------------------------------------------------
// record

struct RecordArgs {
  runtime::CommonOptions common;
  std::string output;
  std::vector<std::string> topics;
  std::string compression = "zstd";
  double duration_s = 0.0;
  int sensor_depth = 4000;  // reader history of best-effort topics: 4 s of 1 kHz frames
  double chunk_mib = 1.0;
  bool sync = false;
  std::vector<std::string> exclude;
  double split_mib = 0.0;
  double split_duration_s = 0.0;
  ProgressMode progress = ProgressMode::kAuto;
  RecordMetadataOptions meta;
  bool images = true;  // RawImage channels per camera for Foxglove
};

struct Item {
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_ns = 0;
  std::uint64_t publish_ns = 0;
  std::vector<std::uint8_t> bytes;
};

// Owns the MCAP writer and its thread. add_channel() is called from the executor thread while
// the writer thread may be writing, hence the mutex around every Writer call.
class RecordSink {
 public:
  explicit RecordSink(bool images) : images_enabled_(images) {}
  ~RecordSink() { stop(); }

  // Every file opened gets the metadata known so far (RecordingMetadata::write_to), each file of a
  // split recording too.
  bool open(const std::string& path, const mcap::WriterOptions& options, const SplitPolicy& split,
            RecordingMetadata& metadata, std::string& error) {
    metadata_ = &metadata;
    if (!writer_.open(path, options, split, [&metadata](mcap::Writer& w) { return metadata.write_to(w); })) {
      error = writer_.error();
      return false;
    }
    thread_ = std::thread([this] { run(); });
    return true;
  }

  std::uint16_t add_channel(const std::string& topic, const std::string& type, const mcap::Metadata& meta,
                            std::string& error) {
    const auto& registry = introspection::builtin_registry();
    const auto text = registry.schema_text(type);
    if (!text) {
      error = "no IDL for type '" + type + "'";
      return 0;
    }
    std::lock_guard l(writer_mutex_);
    const std::uint16_t schema =
        writer_.add_schema(introspection::TypeRegistry::normalize_name(type), "omgidl", *text);
    const std::uint16_t channel = schema == 0 ? 0 : writer_.add_channel(schema, topic, "cdr", meta);
    if (channel == 0) error = writer_.error();
    std::string image_error;
    const bool stereo = introspection::TypeRegistry::normalize_name(type) == foxglove::kStereoFrameSchemaName;
    if (channel != 0 && images_enabled_ && stereo && !images_.add(writer_.current(), channel, topic, image_error)) {
      spdlog::warn("record: no camera image channels for '{}': {}", topic, image_error);
    }
    return channel;
  }

  // Executor thread: a process's configuration goes into the open file as a Metadata record.
  void node_info(const std::vector<std::uint8_t>& bytes) {
    std::lock_guard w(writer_mutex_);
    if (metadata_ != nullptr && !failed_.load() && !metadata_->on_node_info(bytes, writer_.current())) fail(writer_.error());
  }

  // Executor thread. Reuses buffers of written items so a steady stream does not allocate.
  void push(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_ns, std::uint64_t publish_ns,
            const std::vector<std::uint8_t>& bytes) {
    std::unique_lock l(queue_mutex_);
    if (queued_bytes_ > kMaxQueuedBytes) {
      ++overflow_;
      return;
    }
    Item item;
    if (!free_.empty()) {
      item.bytes = std::move(free_.back());
      free_.pop_back();
    }
    item.channel = channel;
    item.sequence = sequence;
    item.log_ns = log_ns;
    item.publish_ns = publish_ns;
    item.bytes.assign(bytes.begin(), bytes.end());
    queued_bytes_ += item.bytes.size();
    queue_.push_back(std::move(item));
    max_queue_ = std::max<std::uint64_t>(max_queue_, queue_.size());
    l.unlock();
    cv_.notify_one();
  }

  // Drains the queue, closes the file. Returns false with the first IO error.
  bool stop() {
    {
      std::lock_guard l(queue_mutex_);
      if (stopped_) return failed_.load() == false;
      stopping_ = true;
    }
    cv_.notify_one();
    if (thread_.joinable()) thread_.join();
    std::lock_guard l(queue_mutex_);
    stopped_ = true;
    std::lock_guard w(writer_mutex_);
    if (!failed_.load() && !writer_.close()) fail(writer_.error());
    return !failed_.load();
  }

  bool failed() const { return failed_.load(); }
  std::string error() const {
    std::lock_guard l(error_mutex_);
    return error_;
  }
  std::uint64_t written() const { return written_.load(); }
  std::uint64_t overflow() const {
    std::lock_guard l(queue_mutex_);
    return overflow_;
  }
  std::uint64_t max_queue() const {
    std::lock_guard l(queue_mutex_);
    return max_queue_;
  }
  std::uint64_t bytes_written() {
    std::lock_guard w(writer_mutex_);
    return writer_.bytes_written();
  }
  // Without the writer's mutex: the status line must not wait for a chunk being compressed.
  std::uint64_t bytes_so_far() const { return writer_.bytes_written(); }
  std::size_t file_count() const { return writer_.file_count(); }
  // After stop().
  const std::vector<std::string>& files() const { return writer_.files(); }
  // After stop(): the camera images written beside the StereoFrame channels.
  const foxglove::StereoImageChannels& images() const { return images_; }

 private:
  static constexpr std::uint64_t kMaxQueuedBytes = 512ull << 20;
  static constexpr std::uint64_t kIdleFlushNs = 100'000'000;

  void fail(const std::string& e) {
    std::lock_guard l(error_mutex_);
    if (!failed_.exchange(true)) error_ = e;
  }

  void run() {
    // Compression can wait (the queue holds it), taking samples out of DDS cannot: a best-effort
    // sample whose shared-memory buffer the publisher needs again is lost. So this thread yields
    // the CPU to the DDS and executor threads on a busy machine.
    setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
    std::deque<Item> batch;
    std::uint64_t last_flush_ns = runtime::monotonic_ns();
    bool dirty = false;  // messages in the open chunk
    while (true) {
      {
        std::unique_lock l(queue_mutex_);
        cv_.wait_for(l, std::chrono::nanoseconds(kIdleFlushNs), [this] { return stopping_ || !queue_.empty(); });
        batch.swap(queue_);
        for (const auto& it : batch) queued_bytes_ -= it.bytes.size();
        if (batch.empty() && stopping_) break;
      }
      if (!batch.empty() && !failed_.load()) {
        std::lock_guard w(writer_mutex_);
        for (auto& it : batch) {
          if (!writer_.write(it.channel, it.sequence, it.log_ns, it.publish_ns, it.bytes) ||
              !images_.write(writer_.current(), it.channel, it.sequence, it.log_ns, it.publish_ns, it.bytes)) {
            fail(writer_.error());
            break;
          }
          ++written_;
          dirty = true;
        }
      }
      // The writer closes chunks on size or log-time span only when a message arrives; with slow
      // traffic this bounds what a crash can take to ~100 ms.
      const std::uint64_t now = runtime::monotonic_ns();
      if (dirty && now - last_flush_ns >= kIdleFlushNs && !failed_.load()) {
        std::lock_guard w(writer_mutex_);
        if (!writer_.flush_chunk()) fail(writer_.error());
        dirty = false;
        last_flush_ns = now;
      }
      if (!batch.empty()) {
        std::lock_guard l(queue_mutex_);
        for (auto& it : batch) {
          if (free_.size() < 256) free_.push_back(std::move(it.bytes));
        }
      }
      batch.clear();
    }
  }

  SplitWriter writer_;
  RecordingMetadata* metadata_ = nullptr;
  std::mutex writer_mutex_;
  bool images_enabled_;
  foxglove::StereoImageChannels images_;  // guarded by writer_mutex_
  mutable std::mutex queue_mutex_;
  std::condition_variable cv_;
  std::deque<Item> queue_;
  std::vector<std::vector<std::uint8_t>> free_;
  std::uint64_t queued_bytes_ = 0;
  std::uint64_t overflow_ = 0;
  std::uint64_t max_queue_ = 0;
  bool stopping_ = false;
  bool stopped_ = false;
  std::atomic<bool> failed_{false};
  std::atomic<std::uint64_t> written_{0};
  mutable std::mutex error_mutex_;
  std::string error_;
  std::thread thread_;
};

struct Recorded {
  std::string type;
  std::uint16_t channel = 0;
  std::uint32_t next_sequence = 0;
  runtime::Subscription<runtime::RawSample>* sub = nullptr;
};

int run_record(const RecordArgs& a) {
  mcap::WriterOptions wo;
  wo.compression = mcap::parse_compression(a.compression);
  wo.zstd_level = 1;
  wo.chunk_size_bytes = static_cast<std::uint64_t>(a.chunk_mib * 1048576.0);
  wo.sync = a.sync;
  wo.profile = "edgeflight";
  wo.validate();

  RecordingMetadata metadata(a.meta);
  ToolNode tool(a.common, "efctl_record");
  RecordSink sink(a.images);
  std::string error;
  SplitPolicy split;
  split.max_bytes = static_cast<std::uint64_t>(a.split_mib * 1048576.0);
  split.max_duration_ns = static_cast<std::uint64_t>(a.split_duration_s * 1e9);
  if (!sink.open(a.output, wo, split, metadata, error)) {
    std::cerr << "efctl record: cannot write " << a.output << ": " << error << "\n";
    return 1;
  }

  std::map<std::string, Recorded> recorded;  // by topic
  std::set<std::string> skipped;
  runtime::Subscription<runtime::RawSample>* node_info_only = nullptr;
  auto discover = [&] {
    for (const auto& [dds_name, t] : tool.discovery().topics()) {
      const std::string& name = t.edgeflight_name;  // recordings hold EdgeFlight names in either wire mode
      if (name.empty() || t.writers == 0 || recorded.count(name) != 0 || skipped.count(name) != 0) continue;
      if (!topic_matches(a.topics, name, a.common.vehicle) ||
          (!a.exclude.empty() && topic_matches(a.exclude, name, a.common.vehicle))) {
        // NodeInfo is read even when not recorded as a topic: the configuration metadata comes from it.
        EndpointInfo w;
        if (name == runtime::topic::kNodeInfo && node_info_only == nullptr && tool.discovery().writer_for(name, w)) {
          node_info_only = &tool.subscribe(w, 1000, [&sink](const runtime::RawSample& s, const runtime::SampleMeta&) {
            sink.node_info(s.bytes);
          });
        }
        continue;
      }
      EndpointInfo w;
      if (!tool.discovery().writer_for(name, w)) continue;
      if (runtime::find_known_type(w.type) == nullptr) {
        const bool ros2_named = runtime::find_known_type(runtime::type_from_wire(w.type, true)) != nullptr;
        spdlog::warn("record: topic '{}' has type '{}', not an EdgeFlight type: skipped{}", name, w.type,
                     ros2_named ? " (a ROS 2-named EdgeFlight type: record with --ros2)" : "");
        skipped.insert(name);
        continue;
      }
      // Any writer on the topic that is reliable/transient-local makes us ask for it too.
      w.reliable = t.reliable;
      w.transient_local = t.transient_local;
      mcap::Metadata meta;
      meta[kMetaReliability] = w.reliable ? "reliable" : "best_effort";
      meta[kMetaDurability] = w.transient_local ? "transient_local" : "volatile";
      // Discovery does not announce the writer's history depth: record the depth of the preset
      // that has this reliability/durability, read from the runtime's preset definition.
      const auto preset = !w.reliable           ? runtime::QosPreset::kSensor
                          : w.transient_local ? runtime::QosPreset::kState
                                              : runtime::QosPreset::kCommand;
      meta[kMetaHistoryDepth] = std::to_string(runtime::summarize(runtime::builtin_writer_qos(preset)).depth);
      meta[kMetaDdsType] = w.type;
      auto& r = recorded[name];
      r.type = w.type;
      r.channel = sink.add_channel(name, w.type, meta, error);
      if (r.channel == 0) {
        spdlog::error("record: cannot add channel for '{}': {}", name, error);
        recorded.erase(name);
        skipped.insert(name);
        continue;
      }
      const int depth = w.reliable ? 1000 : a.sensor_depth;
      Recorded* rp = &r;
      const bool node_info = is_node_info_type(w.type);
      r.sub = &tool.subscribe(w, depth, [rp, &sink, node_info](const runtime::RawSample& s, const runtime::SampleMeta& m) {
        if (node_info) sink.node_info(s.bytes);
        sink.push(rp->channel, rp->next_sequence++, m.reception_stamp_ns, m.source_stamp_ns, s.bytes);
      });
      spdlog::info("record: {} [{}] {}{}", name, w.type, w.reliable ? "reliable" : "best-effort",
                   w.transient_local ? " transient-local" : "");
    }
  };
  auto& ex = tool.node().executor();
  discover();
  ex.add_timer(200'000'000, discover);
  ex.add_timer(50'000'000, [&] {
    if (sink.failed()) tool.node().request_stop();
  });
  if (a.duration_s > 0) {
    ex.add_timer(static_cast<std::uint64_t>(a.duration_s * 1e9), [&] { tool.node().request_stop(); });
  }
  const std::uint64_t start_ns = runtime::monotonic_ns();
  auto lost_in_dds = [&] {
    std::uint64_t lost = 0;
    for (const auto& [name, r] : recorded) lost += r.sub != nullptr ? r.sub->lost() : 0;
    return lost;
  };
  StatusLine status(a.progress);
  RateMeter rate;
  if (status.enabled()) {
    ex.add_timer(500'000'000, [&] {
      const std::uint64_t now = runtime::monotonic_ns();
      RecordProgress p;
      p.elapsed_s = static_cast<double>(now - start_ns) * 1e-9;
      p.topics = recorded.size();
      p.messages = sink.written();
      p.bytes = sink.bytes_so_far();
      p.rate_hz = rate.update(p.messages, now);
      p.lost_dds = lost_in_dds();
      p.dropped_queue = sink.overflow();
      p.files = sink.file_count();
      status.show(format_record_progress(p));
    });
  }
  tool.node().spin();
  status.finish();
  std::printf("recorded the configuration of %zu processes\n", metadata.processes());

  const bool ok = sink.stop();
  std::uint64_t taken = 0;
  for (const auto& [name, r] : recorded) taken += r.sub != nullptr ? r.sub->taken() : 0;
  const std::uint64_t lost = lost_in_dds();
  const auto& files = sink.files();
  const std::string written_to = files.empty()       ? a.output
                                 : files.size() == 1 ? files.front()
                                                     : files.front() + " .. " + files.back() + " (" +
                                                         std::to_string(files.size()) + " files)";
  std::printf("recorded %llu messages on %zu topics to %s (%llu taken, %llu lost in DDS, %llu dropped by a full queue, "
              "max queue %llu; %.1f MiB in %.1f s)\n",
              static_cast<unsigned long long>(sink.written()), recorded.size(), written_to.c_str(),
              static_cast<unsigned long long>(taken), static_cast<unsigned long long>(lost),
              static_cast<unsigned long long>(sink.overflow()), static_cast<unsigned long long>(sink.max_queue()),
              static_cast<double>(sink.bytes_so_far()) / 1048576.0,
              static_cast<double>(runtime::monotonic_ns() - start_ns) * 1e-9);
  const auto& images = sink.images();
  if (images.channel_count() > 0) {
    std::printf("camera images for Foxglove: %llu on %zu foxglove::RawImage topics, %llu frames not convertible%s%s\n",
                static_cast<unsigned long long>(images.images_written()), images.channel_count(),
                static_cast<unsigned long long>(images.failures()), images.failures() > 0 ? ": " : "",
                images.failures() > 0 ? images.first_failure() : "");
  }
  std::fflush(stdout);
  if (!ok) {
    std::cerr << "efctl record: writing " << (files.empty() ? a.output : files.back()) << " failed: " << sink.error()
              << " (chunks written before stay readable: efctl recover)\n";
    return 1;
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// info, recover

struct InfoArgs {
  std::string file;
  bool quick = false;
  bool full_metadata = false;
};

int run_info(const InfoArgs& a) {
  const auto info = mcap::info(a.file, a.quick);
  if (!info.ok) {
    std::cerr << "efctl info: " << a.file << ": " << info.error << "\n";
    return 1;
  }
  std::cout << "file:        " << a.file << "\n" << mcap::format_info(info, a.full_metadata);
  std::cerr << "efctl info: " << a.file << ": messages: read " << info.message_count << ", lost " << info.lost_messages
            << (info.lost_uncounted ? " (+ an unknown number)" : "") << "; damaged chunks " << info.damaged_chunks
            << (info.complete ? "" : "; the file is unfinished") << "\n";
  if (info.message_count == 0) {
    std::cerr << "efctl info: " << a.file << ": no readable message\n";
    return 1;
  }
  const bool damaged = info.damaged_chunks > 0 || info.lost_messages > 0 || info.lost_uncounted ||
                       info.damaged_attachments > 0;
  return damaged || !info.complete ? kExitDataLost : 0;
}

struct RecoverArgs {
  std::string input;
  std::string output;
  std::string compression = "zstd";
  bool tolerate_damage = false;
};

int run_recover(const RecoverArgs& a) {
  mcap::WriterOptions wo;
  wo.compression = mcap::parse_compression(a.compression);
  const auto r = mcap::recover(a.input, a.output, wo);
  if (!r.ok) {
    std::cerr << "efctl recover: " << r.error << "\n";
    return 1;
  }
  const auto& in = r.input;
  for (const auto& p : in.problems) std::cerr << "efctl recover: " << a.input << ": warning: " << p << "\n";
  const std::string summary =
      in.expected_known ? ", its summary counts " + std::to_string(in.expected_messages) + " messages" : "";
  std::printf("recovered %llu messages from %llu chunks into %s (input %s%s; chunks found through %s); lost %llu "
              "messages%s in %llu damaged chunks\n",
              static_cast<unsigned long long>(in.messages), static_cast<unsigned long long>(in.chunks),
              a.output.c_str(), in.complete ? "complete" : "unfinished", summary.c_str(),
              in.used_index ? "its summary's chunk index" : "a scan of its records",
              static_cast<unsigned long long>(in.lost_messages), in.lost_uncounted ? " and an unknown number more" : "",
              static_cast<unsigned long long>(in.damaged_chunks));
  // An unfinished input whose end is clean is what a killed recorder leaves: the copy loses
  // nothing that is in the file, so that alone is not an error.
  return read_status(in, "recover", a.input, a.tolerate_damage, false);
}

}  // namespace

void add_record_commands(CLI::App& app) {
  {
    auto a = std::make_shared<RecordArgs>();
    auto* c = add_tool_subcommand(app, "record", "record EdgeFlight topics of the domain into an MCAP file", a->common);
    c->add_option("-o,--output", a->output, "MCAP file to write")->required();
    c->add_option("--topics", a->topics, "glob patterns of topics to record, with or without the vehicle prefix "
                                         "(default: every EdgeFlight topic)");
    c->add_option("--compression", a->compression, "zstd | lz4 | none")->capture_default_str()
        ->check(CLI::IsMember({"zstd", "lz4", "none"}));
    c->add_option("--duration", a->duration_s, "stop after S seconds (0 = until Ctrl-C)")->check(CLI::NonNegativeNumber);
    c->add_option("--sensor-depth", a->sensor_depth, "reader history depth of best-effort topics")
        ->capture_default_str()->check(CLI::Range(1, 100000));
    c->add_option("--chunk-mib", a->chunk_mib, "chunk size [MiB]")->capture_default_str()->check(CLI::Range(0.01, 64.0));
    c->add_flag("--sync", a->sync, "fdatasync after every chunk (power-loss safety, slower)");
    c->add_option("--exclude", a->exclude, "glob patterns of topics not to record (same rules as --topics, applied "
                                           "after it); repeatable");
    c->add_option("--split-size", a->split_mib, "start the next file (NAME_000.mcap, NAME_001.mcap, ...) before this "
                                                "one would pass MIB [MiB]")->check(CLI::Range(0.1, 1e7));
    c->add_option("--split-duration", a->split_duration_s, "start the next file once this one spans S seconds of log "
                                                           "time")->check(CLI::Range(0.1, 1e7));
    add_progress_flags(c, a->progress);
    add_record_metadata_options(*c, a->meta);
    c->add_flag("!--no-images", a->images,
                "no foxglove::RawImage channels <stereo topic>/left and /right beside each StereoFrame topic");
    c->final_callback([a] { exit_status() = run_logged(a->common, "record", [a] { return run_record(*a); }); });
  }
  {
    auto a = std::make_shared<InfoArgs>();
    auto* c = app.add_subcommand("info", "topics, types, counts, rates, compression, completeness and damage of an MCAP file (every chunk checked)");
    c->add_option("file", a->file, "MCAP file")->required();
    c->add_flag("--quick", a->quick, "from the summary alone (no chunk is read or checked)");
    c->add_flag("--metadata,--verbose", a->full_metadata, "print metadata values in full (default: one line each)");
    c->final_callback([a] { exit_status() = run_info(*a); });
  }
  {
    auto a = std::make_shared<RecoverArgs>();
    auto* c = app.add_subcommand("recover", "write a valid indexed copy of an unfinished or damaged MCAP file");
    c->add_option("input", a->input, "MCAP file to read")->required();
    c->add_option("-o,--output", a->output, "MCAP file to write")->required();
    c->add_option("--compression", a->compression, "zstd | lz4 | none")->capture_default_str()
        ->check(CLI::IsMember({"zstd", "lz4", "none"}));
    c->add_flag("--tolerate-damage", a->tolerate_damage, "exit 0 even when messages were lost");
    c->final_callback([a] { exit_status() = run_recover(*a); });
  }
}

}  // namespace recording
}  // namespace edgeflight::efctl
