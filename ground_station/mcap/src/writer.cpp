#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "records.hpp"

namespace edgeflight::mcap {

using detail::ChunkIndexEntry;
using detail::Out;

void WriterOptions::validate() const {
  if (zstd_level < 1 || zstd_level > 19)
    throw std::invalid_argument("zstd_level: " + std::to_string(zstd_level) + " is outside [1, 19]");
  if (chunk_size_bytes < 1024 || chunk_size_bytes > (1ull << 30))
    throw std::invalid_argument("chunk_size_bytes: " + std::to_string(chunk_size_bytes) +
                                " is outside [1024, 1073741824]");
  if (chunk_duration_ns == 0)
    throw std::invalid_argument("chunk_duration_ns: 0 is outside [1, 2^64)");
}

struct Writer::Impl {
  int fd = -1;
  std::string path;
  WriterOptions options;
  std::string error;
  bool failed = false;
  std::uint64_t offset = 0;
  std::uint32_t data_crc = 0;

  std::vector<SchemaRecord> schemas;
  std::vector<ChannelRecord> channels;

  std::vector<std::uint8_t> chunk;  // uncompressed records of the open chunk
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_messages;
  std::uint64_t chunk_start_ns = UINT64_MAX, chunk_end_ns = 0;
  std::vector<std::uint8_t> compressed, record;

  std::vector<detail::ChunkIndexEntry> chunk_indexes;
  std::uint64_t message_count = 0;
  std::uint64_t start_ns = UINT64_MAX, end_ns = 0;
  std::map<std::uint16_t, std::uint64_t> per_channel;

  struct AttachmentIndexEntry {
    std::uint64_t offset = 0, length = 0, log_time_ns = 0, create_time_ns = 0, data_size = 0;
    std::string name, media_type;
  };
  struct MetadataIndexEntry {
    std::uint64_t offset = 0, length = 0;
    std::string name;
  };
  std::vector<AttachmentIndexEntry> attachment_indexes;
  std::vector<MetadataIndexEntry> metadata_indexes;

  bool fail(std::string what) {
    if (!failed) error = std::move(what);
    failed = true;
    return false;
  }

  // Everything before DataEnd feeds the data-section CRC.
  bool put(std::span<const std::uint8_t> bytes, bool data_section = true) {
    if (failed) return false;
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        return fail("writing " + path + ": " + std::strerror(errno) +
                    " (the file is readable up to its last finished chunk; efctl recover restores it)");
      }
      done += static_cast<std::size_t>(n);
    }
    if (data_section) data_crc = detail::crc32_update(data_crc, bytes);
    offset += bytes.size();
    return true;
  }

  bool sync_if_asked() {
    if (options.sync && ::fdatasync(fd) != 0 && errno != EINVAL)
      return fail("fdatasync " + path + ": " + std::strerror(errno));
    return true;
  }

  static void schema_record(Out& o, const SchemaRecord& s) {
    const auto at = o.begin_record(detail::kSchema);
    o.u16(s.id);
    o.str(s.name);
    o.str(s.encoding);
    o.u32(static_cast<std::uint32_t>(s.data.size()));
    o.bytes(s.data);
    o.end_record(at);
  }
  static void channel_record(Out& o, const ChannelRecord& c) {
    const auto at = o.begin_record(detail::kChannel);
    o.u16(c.id);
    o.u16(c.schema_id);
    o.str(c.topic);
    o.str(c.message_encoding);
    o.string_map(c.metadata);
    o.end_record(at);
  }

  bool flush_chunk() {
    if (failed) return false;
    if (chunk.empty()) return true;
    detail::ChunkIndexEntry entry;
    entry.start_ns = chunk_start_ns;
    entry.end_ns = chunk_end_ns;
    entry.compression = std::string(compression_name(options.compression));
    entry.uncompressed_size = chunk.size();
    std::string cerr;
    if (!detail::compress(options.compression, options.zstd_level, chunk, compressed, cerr)) return fail(cerr);
    entry.compressed_size = compressed.size();

    record.clear();
    Out o(record);
    const auto at = o.begin_record(detail::kChunk);
    o.u64(entry.start_ns);
    o.u64(entry.end_ns);
    o.u64(entry.uncompressed_size);
    o.u32(detail::crc32(chunk));
    o.str(entry.compression);
    o.u64(compressed.size());
    o.bytes(compressed);
    o.end_record(at);
    entry.offset = offset;
    entry.length = record.size();
    // Message indexes follow their chunk; the whole group goes out in one write so a crash
    // leaves either all of it or a visibly truncated tail.
    for (auto& [channel_id, list] : chunk_messages) {
      std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      entry.index_offsets[channel_id] = offset + record.size();
      const auto mi = o.begin_record(detail::kMessageIndex);
      o.u16(channel_id);
      const auto arr = o.begin_u32();
      for (const auto& [t, off] : list) {
        o.u64(t);
        o.u64(off);
      }
      o.end_u32(arr);
      o.end_record(mi);
    }
    entry.index_length = record.size() - entry.length;
    if (!put(record)) return false;
    chunk_indexes.push_back(std::move(entry));
    chunk.clear();
    chunk_messages.clear();
    chunk_start_ns = UINT64_MAX;
    chunk_end_ns = 0;
    return sync_if_asked();
  }
};

Writer::Writer() : impl_(std::make_unique<Impl>()) {}
Writer::~Writer() { close(); }

bool Writer::open(const std::string& path, const WriterOptions& options) {
  close();
  impl_ = std::make_unique<Impl>();
  auto& m = *impl_;
  try {
    options.validate();
  } catch (const std::invalid_argument& e) {
    return m.fail(e.what());
  }
  m.options = options;
  m.path = path;
  m.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (m.fd < 0) return m.fail("cannot create " + path + ": " + std::strerror(errno));
  std::vector<std::uint8_t> b(std::begin(detail::kMagic), std::end(detail::kMagic));
  Out o(b);
  const auto at = o.begin_record(detail::kHeader);
  o.str(options.profile);
  o.str(options.library);
  o.end_record(at);
  return m.put(b) && m.sync_if_asked();
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  return add_schema(name, encoding,
                    std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(data.data()), data.size()));
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding, std::span<const std::uint8_t> data) {
  auto& m = *impl_;
  if (m.fd < 0 || m.failed) return 0;
  for (const auto& s : m.schemas)
    if (s.name == name && s.encoding == encoding && std::equal(s.data.begin(), s.data.end(), data.begin(), data.end()))
      return s.id;
  if (m.schemas.size() >= 65535) {
    m.fail("too many schemas");
    return 0;
  }
  SchemaRecord s;
  s.id = static_cast<std::uint16_t>(m.schemas.size() + 1);
  s.name = std::string(name);
  s.encoding = std::string(encoding);
  s.data.assign(data.begin(), data.end());
  std::vector<std::uint8_t> b;
  Out o(b);
  Impl::schema_record(o, s);
  if (!m.put(b)) return 0;
  m.schemas.push_back(std::move(s));
  return m.schemas.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                  const Metadata& metadata) {
  auto& m = *impl_;
  if (m.fd < 0 || m.failed) return 0;
  if (schema_id > m.schemas.size()) {
    m.fail("add_channel: unknown schema id " + std::to_string(schema_id));
    return 0;
  }
  if (m.channels.size() >= 65535) {
    m.fail("too many channels");
    return 0;
  }
  ChannelRecord c;
  c.id = static_cast<std::uint16_t>(m.channels.size() + 1);
  c.schema_id = schema_id;
  c.topic = std::string(topic);
  c.message_encoding = std::string(message_encoding);
  c.metadata = metadata;
  std::vector<std::uint8_t> b;
  Out o(b);
  Impl::channel_record(o, c);
  if (!m.put(b)) return 0;
  m.channels.push_back(std::move(c));
  return m.channels.back().id;
}

bool Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  auto& m = *impl_;
  if (m.fd < 0) return m.fail("write: file is not open");
  if (m.failed) return false;
  if (channel_id == 0 || channel_id > m.channels.size())
    return m.fail("write: unknown channel id " + std::to_string(channel_id));
  Out o(m.chunk);
  const std::uint64_t at_offset = m.chunk.size();
  const auto at = o.begin_record(detail::kMessage);
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time_ns);
  o.u64(publish_time_ns);
  o.bytes(data);
  o.end_record(at);
  m.chunk_messages[channel_id].emplace_back(log_time_ns, at_offset);
  m.chunk_start_ns = std::min(m.chunk_start_ns, log_time_ns);
  m.chunk_end_ns = std::max(m.chunk_end_ns, log_time_ns);
  m.start_ns = std::min(m.start_ns, log_time_ns);
  m.end_ns = std::max(m.end_ns, log_time_ns);
  ++m.message_count;
  ++m.per_channel[channel_id];
  if (m.chunk.size() >= m.options.chunk_size_bytes || m.chunk_end_ns - m.chunk_start_ns >= m.options.chunk_duration_ns)
    return m.flush_chunk();
  return true;
}

bool Writer::write_metadata(std::string_view name, const Metadata& metadata) {
  auto& m = *impl_;
  if (m.fd < 0) return m.fail("write_metadata: file is not open");
  if (m.failed) return false;
  std::vector<std::uint8_t> b;
  Out o(b);
  const auto at = o.begin_record(detail::kMetadata);
  o.str(name);
  o.string_map(metadata);
  o.end_record(at);
  const std::uint64_t offset = m.offset;
  if (!m.put(b) || !m.sync_if_asked()) return false;
  m.metadata_indexes.push_back({offset, b.size(), std::string(name)});
  return true;
}

bool Writer::write_attachment(std::string_view name, std::string_view media_type, std::span<const std::uint8_t> data,
                              std::uint64_t log_time_ns, std::uint64_t create_time_ns) {
  auto& m = *impl_;
  if (m.fd < 0) return m.fail("write_attachment: file is not open");
  if (m.failed) return false;
  std::vector<std::uint8_t> b;
  Out o(b);
  const auto at = o.begin_record(detail::kAttachment);
  o.u64(log_time_ns);
  o.u64(create_time_ns);
  o.str(name);
  o.str(media_type);
  o.u64(data.size());
  o.bytes(data);
  // The CRC covers every field before it (after the record's opcode and length).
  o.u32(detail::crc32(std::span<const std::uint8_t>(b).subspan(at + 8)));
  o.end_record(at);
  const std::uint64_t offset = m.offset;
  if (!m.put(b) || !m.sync_if_asked()) return false;
  m.attachment_indexes.push_back(
      {offset, b.size(), log_time_ns, create_time_ns, data.size(), std::string(name), std::string(media_type)});
  return true;
}

bool Writer::flush_chunk() { return impl_->fd >= 0 && impl_->flush_chunk(); }

bool Writer::close() {
  auto& m = *impl_;
  if (m.fd < 0) return !m.failed;
  bool ok = m.flush_chunk();
  if (ok) {
    std::vector<std::uint8_t> b;
    Out o(b);
    auto at = o.begin_record(detail::kDataEnd);
    o.u32(m.data_crc);
    o.end_record(at);
    ok = m.put(b);
  }
  if (ok) {
    const std::uint64_t summary_start = m.offset;
    std::vector<std::uint8_t> s;
    Out o(s);
    struct Group { std::uint8_t op; std::uint64_t start, length; };
    std::vector<Group> groups;
    auto group = [&](std::uint8_t op, auto&& body) {
      const std::size_t begin = s.size();
      body();
      if (s.size() > begin) groups.push_back({op, summary_start + begin, s.size() - begin});
    };
    group(detail::kSchema, [&] { for (const auto& x : m.schemas) Impl::schema_record(o, x); });
    group(detail::kChannel, [&] { for (const auto& x : m.channels) Impl::channel_record(o, x); });
    group(detail::kStatistics, [&] {
      const auto at = o.begin_record(detail::kStatistics);
      o.u64(m.message_count);
      o.u16(static_cast<std::uint16_t>(m.schemas.size()));
      o.u32(static_cast<std::uint32_t>(m.channels.size()));
      o.u32(static_cast<std::uint32_t>(m.attachment_indexes.size()));
      o.u32(static_cast<std::uint32_t>(m.metadata_indexes.size()));
      o.u32(static_cast<std::uint32_t>(m.chunk_indexes.size()));
      o.u64(m.message_count ? m.start_ns : 0);
      o.u64(m.message_count ? m.end_ns : 0);
      const auto map = o.begin_u32();
      for (const auto& [id, n] : m.per_channel) {
        o.u16(id);
        o.u64(n);
      }
      o.end_u32(map);
      o.end_record(at);
    });
    group(detail::kChunkIndex, [&] {
      for (const auto& c : m.chunk_indexes) {
        const auto at = o.begin_record(detail::kChunkIndex);
        o.u64(c.start_ns);
        o.u64(c.end_ns);
        o.u64(c.offset);
        o.u64(c.length);
        const auto map = o.begin_u32();
        for (const auto& [id, off] : c.index_offsets) {
          o.u16(id);
          o.u64(off);
        }
        o.end_u32(map);
        o.u64(c.index_length);
        o.str(c.compression);
        o.u64(c.compressed_size);
        o.u64(c.uncompressed_size);
        o.end_record(at);
      }
    });
    group(detail::kAttachmentIndex, [&] {
      for (const auto& a : m.attachment_indexes) {
        const auto at = o.begin_record(detail::kAttachmentIndex);
        o.u64(a.offset);
        o.u64(a.length);
        o.u64(a.log_time_ns);
        o.u64(a.create_time_ns);
        o.u64(a.data_size);
        o.str(a.name);
        o.str(a.media_type);
        o.end_record(at);
      }
    });
    group(detail::kMetadataIndex, [&] {
      for (const auto& x : m.metadata_indexes) {
        const auto at = o.begin_record(detail::kMetadataIndex);
        o.u64(x.offset);
        o.u64(x.length);
        o.str(x.name);
        o.end_record(at);
      }
    });
    const std::uint64_t summary_offset_start = summary_start + s.size();
    for (const auto& g : groups) {
      const auto at = o.begin_record(detail::kSummaryOffset);
      o.u8(g.op);
      o.u64(g.start);
      o.u64(g.length);
      o.end_record(at);
    }
    o.u8(detail::kFooter);
    o.u64(8 + 8 + 4);  // written before the CRC, which covers it
    o.u64(summary_start);
    o.u64(summary_offset_start);
    // The summary CRC covers the summary, the offsets and the footer up to this field.
    o.u32(detail::crc32(s));
    s.insert(s.end(), std::begin(detail::kMagic), std::end(detail::kMagic));
    ok = m.put(s, false);
  }
  if (ok && m.options.sync && ::fsync(m.fd) != 0) ok = m.fail("fsync " + m.path + ": " + std::strerror(errno));
  if (::close(m.fd) != 0 && ok) ok = m.fail("closing " + m.path + ": " + std::strerror(errno));
  m.fd = -1;
  return ok;
}

bool Writer::is_open() const { return impl_->fd >= 0; }
const std::string& Writer::error() const { return impl_->error; }
std::uint64_t Writer::message_count() const { return impl_->message_count; }
std::uint64_t Writer::bytes_written() const { return impl_->offset; }

std::uint64_t Writer::open_chunk_bytes() const {
  const auto& m = *impl_;
  if (m.chunk.empty()) return 0;
  // Chunk record header and fields, then per channel a MessageIndex record of 16-byte entries.
  std::uint64_t n = 9 + 8 + 8 + 8 + 4 + 4 + compression_name(m.options.compression).size() + 8 + m.chunk.size();
  for (const auto& [channel, list] : m.chunk_messages) n += 9 + 2 + 4 + 16 * list.size();
  return n;
}

const std::vector<SchemaRecord>& Writer::schemas() const { return impl_->schemas; }
const std::vector<ChannelRecord>& Writer::channels() const { return impl_->channels; }

}  // namespace edgeflight::mcap
