#pragma once
// A small MCAP (https://mcap.dev/spec, version 0) writer and reader: chunked, indexed, crash-safe.
//
// Writer layout: magic, Header, then per channel its Schema and Channel records (unchunked, written
// as soon as they are added), Metadata and Attachment records (unchunked, written when given),
// Chunks each followed by its MessageIndex records, DataEnd, the Summary section (Schema, Channel,
// Statistics, ChunkIndex, AttachmentIndex, MetadataIndex) and SummaryOffset records, Footer, magic.
// Every finished chunk is written in one go and flushed, so after SIGKILL or power loss a file is
// readable up to its last finished chunk and `recover` turns it into a valid indexed file again.
// No exceptions after open() except from WriterOptions::validate(): IO errors return false and are
// described by error().
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace edgeflight::mcap {

enum class Compression : std::uint8_t { kNone, kZstd, kLz4 };
std::string_view compression_name(Compression c);  // "", "zstd", "lz4" as in the file
// Parses "none" | "zstd" | "lz4"; throws std::invalid_argument naming the value.
Compression parse_compression(std::string_view name);

struct WriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 1;                           // 1..19; 1 keeps up with camera rates
  std::uint64_t chunk_size_bytes = 1u << 20;    // close a chunk once its records reach this size
  std::uint64_t chunk_duration_ns = 100'000'000;  // ... or once its messages span this much log time
  bool sync = false;                            // fdatasync after every chunk (power-loss safety)
  std::string profile;                          // Header.profile ("" = none)
  std::string library = "edgeflight-mcap";
  void validate() const;                        // throws std::invalid_argument
};

using Metadata = std::map<std::string, std::string>;

// Not thread-safe: a recorder feeding it from several DDS listener threads holds one mutex around
// every call. Chunks close on size or on the log-time span of their messages; when traffic is slow
// the recorder calls flush_chunk() from a timer (e.g. every chunk_duration_ns) so little is lost.
struct SchemaRecord;
struct ChannelRecord;

class Writer {
 public:
  Writer();
  ~Writer();  // closes (writes the summary) if still open
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Creates/truncates `path`. Returns false (see error()) when it cannot be created or written.
  bool open(const std::string& path, const WriterOptions& options);
  // Returns the new schema id (>= 1), or 0 on error. Same (name, encoding, data) -> same id.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::span<const std::uint8_t> data);
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  // Returns the new channel id (>= 1), or 0 on error.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const Metadata& metadata);
  bool write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::span<const std::uint8_t> data);
  // A Metadata record (name + string map), e.g. the configuration a recording was made with.
  bool write_metadata(std::string_view name, const Metadata& metadata);
  // An Attachment record (a file carried by the recording), with its CRC.
  bool write_attachment(std::string_view name, std::string_view media_type, std::span<const std::uint8_t> data,
                        std::uint64_t log_time_ns, std::uint64_t create_time_ns);
  // Writes the open chunk now (a recorder calls this from a timer when traffic is slow).
  bool flush_chunk();
  // Finishes the file: last chunk, DataEnd, summary, footer. Idempotent.
  bool close();

  bool is_open() const;
  const std::string& error() const;
  std::uint64_t message_count() const;
  std::uint64_t bytes_written() const;
  // What the open chunk will add to the file at most (uncompressed, with its MessageIndex records).
  std::uint64_t open_chunk_bytes() const;
  // Schemas and channels added so far, in id order (what a file that continues this one repeats).
  const std::vector<SchemaRecord>& schemas() const;
  const std::vector<ChannelRecord>& channels() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SchemaRecord {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::vector<std::uint8_t> data;
};

struct ChannelRecord {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  Metadata metadata;
};

struct MessageView {
  const ChannelRecord* channel = nullptr;
  const SchemaRecord* schema = nullptr;  // nullptr when the channel has schema id 0
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::uint8_t> data;    // valid only during the callback
};

struct MetadataRecord {
  std::string name;
  Metadata metadata;
  std::uint64_t offset = 0;  // of the record in the file
};

struct AttachmentRecord {
  std::string name;
  std::string media_type;
  std::uint64_t log_time_ns = 0;
  std::uint64_t create_time_ns = 0;
  std::vector<std::uint8_t> data;
  std::uint64_t data_size = 0;
  std::uint32_t crc = 0;      // as stored; 0: the writer computed none
  bool crc_ok = true;         // false: the stored CRC does not match the record (the data is damaged)
  std::uint64_t offset = 0;
};

// The Metadata and Attachment records of a file: found through the summary's MetadataIndex and
// AttachmentIndex records where it is intact and they point at intact records, else by scanning
// the data section past damaged records (as the message read does). A damaged record is skipped
// and named in problems; an attachment whose CRC does not match is kept with crc_ok false.
struct FileRecords {
  std::vector<MetadataRecord> metadata;
  std::vector<AttachmentRecord> attachments;
  bool used_index = false;
  std::vector<std::string> problems;
};

// Return false to stop early.
using MessageCallback = std::function<bool(const MessageView&)>;

// What a read delivered and what it met that it could not deliver. A damaged chunk (CRC mismatch,
// undecodable, broken framing) is skipped and the read goes on with the next chunk: found through
// the summary's chunk index where the file has an intact one, else by scanning for the next chunk
// record. Lost messages are counted exactly where the file says what the damaged part held (its
// MessageIndex records, which follow every chunk); where nothing says, lost_uncounted is set.
struct ReadReport {
  bool ok = false;                 // the file was open and had the leading magic
  bool complete = false;           // footer and closing magic found
  bool used_index = false;         // chunks were found through the summary's chunk index
  bool stopped_by_callback = false;
  std::uint64_t messages = 0;      // delivered to the callback
  std::uint64_t chunks = 0;        // chunks read
  std::uint64_t damaged_chunks = 0;
  std::uint64_t lost_messages = 0; // messages known to have been in damaged parts
  bool lost_uncounted = false;     // damage whose message count nothing in the file tells
  bool expected_known = false;     // the summary's Statistics said how many messages were written
  std::uint64_t expected_messages = 0;
  std::uint64_t end_offset = 0;    // end of the last complete record met in file order
  std::vector<std::string> problems;  // one line each, in the order met
  std::string error;               // first problem (or why the file could not be read)
  std::uint64_t lost_records = 0;  // damaged attachments recover() could not copy
  bool data_lost() const { return lost_messages > 0 || lost_uncounted || lost_records > 0; }
};

struct ReadOptions {
  bool log_time_order = true;      // false: file order (faster, no buffering of whole chunks)
  bool use_index = true;           // false: find chunks by scanning even when a summary exists
  std::uint64_t start_ns = 0;      // only messages with log time in [start_ns, end_ns)
  std::uint64_t end_ns = UINT64_MAX;
  std::function<void(const std::string&)> on_problem;  // called once per problem as it is met
};

struct TopicSummary {
  std::string topic;
  std::string schema_name;
  std::string schema_encoding;
  std::string message_encoding;
  Metadata metadata;
  std::uint64_t count = 0;
  std::uint64_t first_log_time_ns = 0;
  std::uint64_t last_log_time_ns = 0;
  double rate_hz = 0.0;  // (count - 1) / span, 0 when fewer than two messages
};

struct Info {
  bool ok = false;
  bool complete = false;        // footer + summary present
  bool indexed = false;         // summary with chunk indexes was used
  std::string status;           // "complete" or "unfinished: no footer/summary (...)"
  std::string error;
  std::string profile, library;
  std::uint64_t file_size = 0;
  std::uint64_t message_count = 0;
  std::uint64_t chunk_count = 0;
  bool verified = false;        // every chunk was read and checked (not --quick)
  std::uint64_t damaged_chunks = 0;
  std::uint64_t lost_messages = 0;   // messages the damaged chunks held (where the file tells)
  bool lost_uncounted = false;
  std::vector<std::string> problems;
  std::uint64_t start_time_ns = 0;
  std::uint64_t end_time_ns = 0;
  double duration_s = 0.0;
  std::map<std::string, std::uint64_t> compression;  // chunk count per compression ("none" for "")
  std::uint64_t compressed_bytes = 0;
  std::uint64_t uncompressed_bytes = 0;
  std::vector<TopicSummary> topics;
  std::vector<MetadataRecord> metadata;
  std::vector<AttachmentRecord> attachments;  // data left empty: info tells size and CRC only
  std::uint64_t damaged_attachments = 0;        // CRC mismatch
};

// Read-only view of a file (memory-mapped). Every access is bounds-checked: a truncated or
// corrupt file gives errors, never a crash.
class Reader {
 public:
  Reader();
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  bool open(const std::string& path, std::string& error);
  // Every readable message (see ReadReport for what is skipped and how it is counted).
  ReadReport read(const MessageCallback& on_message, const ReadOptions& options = {}) const;
  // True when the footer points at an intact summary with chunk indexes.
  bool has_index() const;
  // Schemas/channels known after open() (from the summary) or after scan().
  const std::map<std::uint16_t, SchemaRecord>& schemas() const;
  const std::map<std::uint16_t, ChannelRecord>& channels() const;
  // quick: from the summary alone where it is intact (no chunk is opened); otherwise every chunk
  // is read and checked (CRC, decompressed size, record framing).
  Info info(bool quick = false) const;
  FileRecords records() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

Info info(const std::string& path, bool quick = false);
// The text `efctl info` prints; metadata values are cut to one line unless full_metadata.
std::string format_info(const Info& info, bool full_metadata = false);
// Its metadata and attachments part alone.
std::string format_metadata(const Info& info, bool full_metadata = false);

struct RecoverResult {
  bool ok = false;       // the output was written
  std::string error;
  ReadReport input;      // what was read from the input: kept = input.messages, lost = the rest
};

// Writes to `out_path` a valid, indexed copy holding every readable message of `in_path` in
// log-time order: chunks are found through the input's summary where it is intact, else by
// scanning for chunk records (past damaged ones). Compression of `options` is used.
RecoverResult recover(const std::string& in_path, const std::string& out_path, const WriterOptions& options = {});

}  // namespace edgeflight::mcap
