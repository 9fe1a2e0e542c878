#pragma once
// What a recording says about itself, as MCAP Metadata and Attachment records: the recorder
// ("edgeflight": version, commit, command line, start time, host), the stack description and the
// flight script it was started with, files attached on request, and the configuration in force of
// every process that answered (one "config/<vehicle>/<node>" record per NodeInfo received).
#include <CLI/CLI.hpp>

#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "edgeflight/mcap/mcap.hpp"

namespace edgeflight::efctl::recording {

struct RecordMetadataOptions {
  std::string stack_file;               // --stack: text into the "stack" record
  std::string script_file;              // --script: text into the "script" record, and attached
  std::vector<std::string> attach_files;  // --attach: attached as they are
};

void add_record_metadata_options(CLI::App& command, RecordMetadataOptions& options);

// The NodeInfo topic's type, as discovery announces it (the recorder always reads it, and records
// it as a topic unless --topics/--exclude leave it out).
bool is_node_info_type(const std::string& dds_type);

class RecordingMetadata {
 public:
  // Reads the files now; throws std::runtime_error naming a file that cannot be read (start-up).
  explicit RecordingMetadata(const RecordMetadataOptions& options);

  // A NodeInfo sample (CDR with its encapsulation header). When it comes from a process not seen
  // yet, it is remembered and written into `writer` (the open file); false only when writing failed.
  // A malformed sample is logged and ignored. Thread-safe.
  bool on_node_info(std::span<const std::uint8_t> cdr, mcap::Writer& writer);

  // Writes every record known so far into `writer`, a file just opened: the recorder calls this
  // for each file it opens, so that every file of a split recording carries all of it.
  bool write_to(mcap::Writer& writer) const;

  std::size_t processes() const;

 private:
  struct Attachment {
    std::string name, media_type;
    std::vector<std::uint8_t> data;
    std::uint64_t create_time_ns = 0;
  };
  std::uint64_t start_ns_ = 0;
  std::vector<std::pair<std::string, mcap::Metadata>> fixed_;  // recorder, stack, script
  std::vector<Attachment> attachments_;
  mutable std::mutex mutex_;
  std::vector<std::string> seen_;                              // identity of each process answered
  std::vector<std::pair<std::string, mcap::Metadata>> configs_;
};

}  // namespace edgeflight::efctl::recording
