#pragma once
// The recorder's file writer: one mcap::Writer at a time, closed and followed by the next file when
// the current one reaches a size or log-time span (efctl record --split-size / --split-duration).
// Every file is a complete MCAP of its own: the schemas and channels of the file before (whoever
// added them, also through current()) are written again at the start of each new file, in id
// order, so a channel keeps its id in every file. The split is done inside write(), between two messages, so no message is lost
// or written twice. Not thread-safe (the recorder holds one mutex around every call).
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "edgeflight/mcap/mcap.hpp"

namespace edgeflight::efctl::recording {

struct SplitPolicy {
  std::uint64_t max_bytes = 0;         // 0 = no size limit
  std::uint64_t max_duration_ns = 0;   // log time from a file's first message; 0 = no limit
  bool splits() const { return max_bytes > 0 || max_duration_ns > 0; }
};

// `output` with "_NNN" (index, at least three digits) before its ".mcap" extension, or appended
// when it has none: run.mcap -> run_000.mcap, run_001.mcap, ...
std::string split_file_name(const std::string& output, std::size_t index);

class SplitWriter {
 public:
  // Called after each file is opened and its schemas and channels are written (the first file
  // included); a false return fails the writer. For records every file should hold.
  using OnOpen = std::function<bool(mcap::Writer&)>;

  // Without a splitting policy the file is `output` itself, else split_file_name(output, 0).
  bool open(const std::string& output, const mcap::WriterOptions& options, const SplitPolicy& policy = {},
            OnOpen on_open = {});
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::span<const std::uint8_t> data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const mcap::Metadata& metadata);
  bool write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::span<const std::uint8_t> data);
  bool flush_chunk();
  bool close();
  // The file being written, for records written beside the recorder's messages (e.g. the camera
  // images derived from one): they go into the file of the message written last.
  mcap::Writer& current() { return writer_; }

  const std::string& error() const { return error_.empty() ? writer_.error() : error_; }
  std::uint64_t message_count() const { return messages_before_ + writer_.message_count(); }
  // Bytes of every file so far; safe to read from any thread without the recorder's mutex.
  std::uint64_t bytes_written() const { return total_bytes_.load(std::memory_order_relaxed); }
  // Every file written or being written, in order.
  const std::vector<std::string>& files() const { return files_; }
  std::size_t file_count() const { return file_count_.load(std::memory_order_relaxed); }

 private:
  bool open_file(const std::vector<mcap::SchemaRecord>& schemas, const std::vector<mcap::ChannelRecord>& channels);
  bool due(std::uint64_t log_time_ns, std::size_t message_bytes) const;
  void note_bytes();

  mcap::Writer writer_;
  mcap::WriterOptions options_;
  SplitPolicy policy_;
  OnOpen on_open_;
  std::string output_;
  std::string error_;
  std::vector<std::string> files_;
  std::atomic<std::size_t> file_count_{0};
  std::uint64_t messages_before_ = 0;  // in files already closed
  std::uint64_t bytes_before_ = 0;
  std::atomic<std::uint64_t> total_bytes_{0};
  std::uint64_t file_messages_ = 0;
  std::uint64_t file_first_log_ns_ = 0;
};

}  // namespace edgeflight::efctl::recording
