#include "record_split.hpp"

#include <cstdio>

namespace edgeflight::efctl::recording {

namespace {
// What a message adds to a file besides its payload: its record's opcode, length, channel id,
// sequence, log and publish time, and its entry (log time, offset) in its chunk's MessageIndex.
constexpr std::uint64_t kMessageRecordOverhead = (1 + 8 + 2 + 4 + 8 + 8) + (8 + 8);
}  // namespace

std::string split_file_name(const std::string& output, std::size_t index) {
  char n[32];
  std::snprintf(n, sizeof n, "_%03zu", index);
  constexpr std::string_view ext = ".mcap";
  if (output.size() > ext.size() && output.compare(output.size() - ext.size(), ext.size(), ext) == 0)
    return output.substr(0, output.size() - ext.size()) + n + std::string(ext);
  return output + n;
}

bool SplitWriter::open(const std::string& output, const mcap::WriterOptions& options, const SplitPolicy& policy,
                       OnOpen on_open) {
  output_ = output;
  options_ = options;
  policy_ = policy;
  on_open_ = std::move(on_open);
  return open_file({}, {});
}

bool SplitWriter::open_file(const std::vector<mcap::SchemaRecord>& schemas,
                            const std::vector<mcap::ChannelRecord>& channels) {
  const std::string path = policy_.splits() ? split_file_name(output_, files_.size()) : output_;
  if (!writer_.open(path, options_)) return false;
  files_.push_back(path);
  file_count_.store(files_.size(), std::memory_order_relaxed);
  file_messages_ = 0;
  // Ids are given in order of addition, so adding them in id order reproduces every id.
  for (const auto& s : schemas) {
    if (writer_.add_schema(s.name, s.encoding, s.data) != s.id) {
      error_ = "repeating schema '" + s.name + "' in " + path + " failed: " + writer_.error();
      return false;
    }
  }
  for (const auto& c : channels) {
    if (writer_.add_channel(c.schema_id, c.topic, c.message_encoding, c.metadata) != c.id) {
      error_ = "repeating channel '" + c.topic + "' in " + path + " failed: " + writer_.error();
      return false;
    }
  }
  if (on_open_ && !on_open_(writer_)) {
    if (error_.empty()) error_ = "writing the records of a new file to " + path + " failed: " + writer_.error();
    return false;
  }
  note_bytes();
  return true;
}

std::uint16_t SplitWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  const std::uint16_t id = writer_.add_schema(name, encoding, data);
  note_bytes();
  return id;
}

std::uint16_t SplitWriter::add_schema(std::string_view name, std::string_view encoding,
                                      std::span<const std::uint8_t> data) {
  return add_schema(name, encoding, std::string_view(reinterpret_cast<const char*>(data.data()), data.size()));
}

std::uint16_t SplitWriter::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                       const mcap::Metadata& metadata) {
  const std::uint16_t id = writer_.add_channel(schema_id, topic, message_encoding, metadata);
  note_bytes();
  return id;
}

bool SplitWriter::due(std::uint64_t log_time_ns, std::size_t message_bytes) const {
  if (file_messages_ == 0) return false;  // every file holds at least one message
  if (policy_.max_bytes > 0 &&
      writer_.bytes_written() + writer_.open_chunk_bytes() + message_bytes + kMessageRecordOverhead > policy_.max_bytes)
    return true;
  return policy_.max_duration_ns > 0 && log_time_ns >= file_first_log_ns_ &&
         log_time_ns - file_first_log_ns_ >= policy_.max_duration_ns;
}

bool SplitWriter::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                        std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  if (policy_.splits() && due(log_time_ns, data.size())) {
    const std::vector<mcap::SchemaRecord> schemas = writer_.schemas();
    const std::vector<mcap::ChannelRecord> channels = writer_.channels();
    if (!writer_.close()) return false;
    messages_before_ += writer_.message_count();
    bytes_before_ += writer_.bytes_written();
    if (!open_file(schemas, channels)) return false;
  }
  if (!writer_.write(channel_id, sequence, log_time_ns, publish_time_ns, data)) return false;
  if (file_messages_++ == 0) file_first_log_ns_ = log_time_ns;
  note_bytes();
  return true;
}

bool SplitWriter::flush_chunk() {
  const bool ok = writer_.flush_chunk();
  note_bytes();
  return ok;
}

bool SplitWriter::close() {
  const bool ok = writer_.close();
  note_bytes();
  return ok;
}

void SplitWriter::note_bytes() {
  total_bytes_.store(bytes_before_ + writer_.bytes_written(), std::memory_order_relaxed);
}

}  // namespace edgeflight::efctl::recording
