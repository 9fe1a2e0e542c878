#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "records.hpp"

namespace edgeflight::mcap {

using detail::ChunkIndexEntry;
using detail::In;

namespace {

struct Statistics {
  bool present = false;
  std::uint64_t message_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t start_ns = 0, end_ns = 0;
  std::map<std::uint16_t, std::uint64_t> per_channel;
};

struct ChunkHeader {
  std::uint64_t start_ns = 0, end_ns = 0, uncompressed_size = 0;
  std::uint32_t crc = 0;
  std::string compression;
  std::span<const std::uint8_t> records;
};

bool parse_chunk(std::span<const std::uint8_t> body, ChunkHeader& h) {
  In in(body);
  h.start_ns = in.u64();
  h.end_ns = in.u64();
  h.uncompressed_size = in.u64();
  h.crc = in.u32();
  h.compression = in.str();
  h.records = in.take(in.u64());
  return in.ok();
}

bool parse_schema(std::span<const std::uint8_t> body, SchemaRecord& s) {
  In in(body);
  s.id = in.u16();
  s.name = in.str();
  s.encoding = in.str();
  const auto d = in.take(in.u32());
  s.data.assign(d.begin(), d.end());
  return in.ok();
}

bool parse_channel(std::span<const std::uint8_t> body, ChannelRecord& c) {
  In in(body);
  c.id = in.u16();
  c.schema_id = in.u16();
  c.topic = in.str();
  c.message_encoding = in.str();
  c.metadata = in.string_map();
  return in.ok();
}

struct RawMessage {
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_ns = 0, publish_ns = 0;
  std::span<const std::uint8_t> data;
};

bool parse_message(std::span<const std::uint8_t> body, RawMessage& m) {
  In in(body);
  m.channel = in.u16();
  m.sequence = in.u32();
  m.log_ns = in.u64();
  m.publish_ns = in.u64();
  m.data = in.take(in.left());
  return in.ok();
}

}  // namespace

struct Reader::Impl {
  std::string path;
  int fd = -1;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;

  mutable std::map<std::uint16_t, SchemaRecord> schemas;
  mutable std::map<std::uint16_t, ChannelRecord> channels;
  mutable std::string profile, library;
  mutable std::map<std::string, std::uint64_t> scan_compression;
  mutable std::uint64_t scan_compressed = 0, scan_uncompressed = 0;

  bool footer_ok = false;
  bool index_ok = false;
  std::string index_error;
  std::vector<ChunkIndexEntry> chunk_indexes;
  Statistics stats;

  ~Impl() {
    if (data != nullptr) ::munmap(const_cast<std::uint8_t*>(data), size);
    if (fd >= 0) ::close(fd);
  }

  std::span<const std::uint8_t> bytes(std::uint64_t offset, std::uint64_t n) const {
    if (offset > size || n > size - offset) return {};
    return {data + offset, static_cast<std::size_t>(n)};
  }

  void load_summary() {
    const std::size_t footer_at = size - 8 - detail::kFooterRecord;
    In f(bytes(footer_at, detail::kFooterRecord));
    if (f.u8() != detail::kFooter || f.u64() != 20) return;
    const std::uint64_t summary_start = f.u64();
    const std::uint64_t summary_offset_start = f.u64();
    const std::uint32_t summary_crc = f.u32();
    if (!f.ok()) return;
    footer_ok = true;
    if (summary_start == 0) {
      index_error = "file has no summary";
      return;
    }
    if (summary_start < 8 || summary_start > footer_at || summary_offset_start > footer_at ||
        (summary_offset_start != 0 && summary_offset_start < summary_start)) {
      index_error = "footer offsets point outside the file";
      return;
    }
    if (summary_crc != 0) {
      const auto covered = bytes(summary_start, footer_at + 1 + 8 + 16 - summary_start);
      if (detail::crc32(covered) != summary_crc) {
        index_error = "summary CRC mismatch";
        return;
      }
    }
    const std::uint64_t end = summary_offset_start != 0 ? summary_offset_start : footer_at;
    In in(bytes(summary_start, end - summary_start));
    while (in.ok() && in.left() > 0) {
      const std::uint8_t op = in.u8();
      const auto body = in.take(in.u64());
      if (!in.ok()) break;
      if (op == detail::kSchema) {
        SchemaRecord s;
        if (parse_schema(body, s)) schemas[s.id] = std::move(s);
      } else if (op == detail::kChannel) {
        ChannelRecord c;
        if (parse_channel(body, c)) channels[c.id] = std::move(c);
      } else if (op == detail::kStatistics) {
        In b(body);
        stats.message_count = b.u64();
        b.u16();
        b.u32();
        b.u32();
        b.u32();
        stats.chunk_count = b.u32();
        stats.start_ns = b.u64();
        stats.end_ns = b.u64();
        In map(b.take(b.u32()));
        while (map.ok() && map.left() > 0) {
          const auto id = map.u16();
          const auto n = map.u64();
          if (map.ok()) stats.per_channel[id] = n;
        }
        stats.present = b.ok() && map.ok();
      } else if (op == detail::kChunkIndex) {
        In b(body);
        ChunkIndexEntry c;
        c.start_ns = b.u64();
        c.end_ns = b.u64();
        c.offset = b.u64();
        c.length = b.u64();
        In map(b.take(b.u32()));
        while (map.ok() && map.left() > 0) {
          const auto id = map.u16();
          const auto off = map.u64();
          if (map.ok()) c.index_offsets[id] = off;
        }
        c.index_length = b.u64();
        c.compression = b.str();
        c.compressed_size = b.u64();
        c.uncompressed_size = b.u64();
        if (b.ok() && map.ok()) chunk_indexes.push_back(std::move(c));
      }
    }
    if (!in.ok()) {
      index_error = "summary section is truncated";
      return;
    }
    std::stable_sort(chunk_indexes.begin(), chunk_indexes.end(),
                     [](const auto& a, const auto& b) { return a.start_ns < b.start_ns; });
    index_ok = true;
  }

  // Decompresses and CRC-checks one chunk body into `out`.
  static bool open_chunk(std::span<const std::uint8_t> body, ChunkHeader& h, std::vector<std::uint8_t>& out,
                         std::string& error) {
    if (!parse_chunk(body, h)) {
      error = "malformed chunk header";
      return false;
    }
    if (!detail::decompress(h.compression, h.records, h.uncompressed_size, out, error)) return false;
    if (h.crc != 0 && detail::crc32(out) != h.crc) {
      error = "chunk CRC mismatch";
      return false;
    }
    return true;
  }
};

Reader::Reader() : impl_(std::make_unique<Impl>()) {}
Reader::~Reader() = default;

bool Reader::open(const std::string& path, std::string& error) {
  impl_ = std::make_unique<Impl>();
  auto& m = *impl_;
  m.path = path;
  m.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (m.fd < 0) {
    error = "cannot open " + path + ": " + std::strerror(errno);
    return false;
  }
  struct stat st{};
  if (::fstat(m.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    error = path + " is not a regular file";
    return false;
  }
  m.size = static_cast<std::size_t>(st.st_size);
  if (m.size < sizeof(detail::kMagic)) {
    error = path + " is not an MCAP file (" + std::to_string(m.size) + " bytes)";
    return false;
  }
  void* p = ::mmap(nullptr, m.size, PROT_READ, MAP_PRIVATE, m.fd, 0);
  if (p == MAP_FAILED) {
    error = "cannot map " + path + ": " + std::strerror(errno);
    return false;
  }
  m.data = static_cast<const std::uint8_t*>(p);
  if (std::memcmp(m.data, detail::kMagic, sizeof(detail::kMagic)) != 0) {
    error = path + " is not an MCAP file (bad magic)";
    return false;
  }
  if (m.size >= 2 * sizeof(detail::kMagic) + detail::kFooterRecord &&
      std::memcmp(m.data + m.size - 8, detail::kMagic, 8) == 0)
    m.load_summary();
  return true;
}

ScanResult Reader::scan(const MessageCallback& on_message) const {
  const auto& m = *impl_;
  ScanResult r;
  if (m.data == nullptr) {
    r.error = "file is not open";
    return r;
  }
  r.ok = true;
  m.scan_compression.clear();
  m.scan_compressed = m.scan_uncompressed = 0;
  std::vector<std::uint8_t> chunk_buf;
  auto note = [&r](std::string e) {
    if (r.error.empty()) r.error = std::move(e);
  };

  // Returns false when the callback asked to stop.
  auto deliver = [&](std::span<const std::uint8_t> body, std::uint64_t where) {
    RawMessage raw;
    if (!parse_message(body, raw)) {
      note("malformed message record at " + std::to_string(where));
      return true;
    }
    const auto ch = m.channels.find(raw.channel);
    if (ch == m.channels.end()) {
      note("message on unknown channel " + std::to_string(raw.channel) + " at " + std::to_string(where));
      return true;
    }
    MessageView v;
    v.channel = &ch->second;
    const auto sc = m.schemas.find(ch->second.schema_id);
    v.schema = sc == m.schemas.end() ? nullptr : &sc->second;
    v.sequence = raw.sequence;
    v.log_time_ns = raw.log_ns;
    v.publish_time_ns = raw.publish_ns;
    v.data = raw.data;
    ++r.messages;
    if (on_message && !on_message(v)) {
      r.stopped_by_callback = true;
      return false;
    }
    return true;
  };

  // Schemas, channels and messages appear both at top level and inside chunks.
  auto common = [&](std::uint8_t op, std::span<const std::uint8_t> body, std::uint64_t where) {
    if (op == detail::kSchema) {
      SchemaRecord s;
      if (parse_schema(body, s)) m.schemas[s.id] = std::move(s);
      else note("malformed schema record at " + std::to_string(where));
    } else if (op == detail::kChannel) {
      ChannelRecord c;
      if (parse_channel(body, c)) m.channels[c.id] = std::move(c);
      else note("malformed channel record at " + std::to_string(where));
    } else if (op == detail::kMessage) {
      return deliver(body, where);
    }
    return true;
  };

  In in(m.data, m.size);
  in.take(sizeof(detail::kMagic));
  bool first = true;
  while (true) {
    const std::uint64_t at = in.pos();
    if (in.left() == 0) {
      note("unfinished: file ends at " + std::to_string(at) + " without a footer");
      break;
    }
    if (in.left() < detail::kRecordPrefix) {
      note("unfinished: truncated record at " + std::to_string(at));
      break;
    }
    const std::uint8_t op = in.u8();
    const std::uint64_t len = in.u64();
    if (len > in.left()) {
      note("unfinished: record at " + std::to_string(at) + " is cut off (" + std::to_string(len) + " bytes claimed, " +
           std::to_string(in.left()) + " left)");
      break;
    }
    const auto body = in.take(len);
    r.end_offset = in.pos();
    if (first && op != detail::kHeader) {
      note("first record is not a Header");
    }
    first = false;
    if (op == detail::kHeader) {
      In h(body);
      m.profile = h.str();
      m.library = h.str();
    } else if (op == detail::kChunk) {
      ChunkHeader h;
      std::string error;
      if (!Impl::open_chunk(body, h, chunk_buf, error)) {
        ++r.bad_chunks;
        note(error + " in chunk at " + std::to_string(at));
        continue;
      }
      ++r.chunks;
      m.scan_compression[h.compression.empty() ? "none" : h.compression]++;
      m.scan_compressed += h.records.size();
      m.scan_uncompressed += chunk_buf.size();
      In c(chunk_buf);
      while (c.left() > 0) {
        const std::uint64_t inner_at = c.pos();
        const std::uint8_t iop = c.u8();
        const auto ibody = c.take(c.u64());
        if (!c.ok()) {
          note("malformed record inside chunk at " + std::to_string(at) + "+" + std::to_string(inner_at));
          break;
        }
        if (!common(iop, ibody, at)) return r;
      }
    } else if (op == detail::kFooter) {
      if (in.left() >= 8 && std::memcmp(m.data + in.pos(), detail::kMagic, 8) == 0) {
        r.complete = true;
        r.end_offset = in.pos() + 8;
      } else {
        note("footer is not followed by the closing magic");
      }
      break;
    } else if (!common(op, body, at)) {
      return r;
    }
  }
  return r;
}

bool Reader::has_index() const { return impl_->index_ok; }

bool Reader::read_indexed(const MessageCallback& on_message, std::string& error, std::uint64_t start_ns,
                          std::uint64_t end_ns) const {
  const auto& m = *impl_;
  if (!m.index_ok) {
    error = m.index_error.empty() ? "file has no footer/summary" : m.index_error;
    return false;
  }
  struct Pending {
    RawMessage raw;
    std::vector<std::uint8_t> data;
  };
  std::vector<Pending> pending;
  std::vector<std::uint8_t> chunk_buf;
  auto emit_until = [&](std::uint64_t limit) {
    std::stable_sort(pending.begin(), pending.end(),
                     [](const Pending& a, const Pending& b) { return a.raw.log_ns < b.raw.log_ns; });
    std::size_t n = 0;
    bool go_on = true;
    for (; n < pending.size() && pending[n].raw.log_ns < limit; ++n) {
      const auto& p = pending[n];
      const auto ch = m.channels.find(p.raw.channel);
      if (ch == m.channels.end()) continue;
      MessageView v;
      v.channel = &ch->second;
      const auto sc = m.schemas.find(ch->second.schema_id);
      v.schema = sc == m.schemas.end() ? nullptr : &sc->second;
      v.sequence = p.raw.sequence;
      v.log_time_ns = p.raw.log_ns;
      v.publish_time_ns = p.raw.publish_ns;
      v.data = p.data;
      if (on_message && !on_message(v)) {
        go_on = false;
        break;
      }
    }
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(go_on ? n : pending.size()));
    return go_on;
  };
  for (const auto& ci : m.chunk_indexes) {
    if (ci.end_ns < start_ns || ci.start_ns >= end_ns) continue;
    if (!emit_until(ci.start_ns)) return true;
    In rec(m.bytes(ci.offset, ci.length));
    const std::uint8_t op = rec.u8();
    const auto body = rec.take(rec.u64());
    if (!rec.ok() || op != detail::kChunk) {
      error = "chunk index points at offset " + std::to_string(ci.offset) + " where there is no chunk";
      return false;
    }
    ChunkHeader h;
    if (!Impl::open_chunk(body, h, chunk_buf, error)) {
      error += " in chunk at " + std::to_string(ci.offset);
      return false;
    }
    In c(chunk_buf);
    while (c.left() > 0) {
      const std::uint8_t iop = c.u8();
      const auto ibody = c.take(c.u64());
      if (!c.ok()) {
        error = "malformed record inside chunk at " + std::to_string(ci.offset);
        return false;
      }
      if (iop != detail::kMessage) continue;
      Pending p;
      if (!parse_message(ibody, p.raw)) {
        error = "malformed message inside chunk at " + std::to_string(ci.offset);
        return false;
      }
      if (p.raw.log_ns < start_ns || p.raw.log_ns >= end_ns) continue;
      p.data.assign(p.raw.data.begin(), p.raw.data.end());
      pending.push_back(std::move(p));
    }
  }
  emit_until(UINT64_MAX);
  return true;
}

const std::map<std::uint16_t, SchemaRecord>& Reader::schemas() const { return impl_->schemas; }
const std::map<std::uint16_t, ChannelRecord>& Reader::channels() const { return impl_->channels; }

Info Reader::info() const {
  const auto& m = *impl_;
  Info out;
  if (m.data == nullptr) {
    out.error = "file is not open";
    return out;
  }
  out.ok = true;
  out.file_size = m.size;
  std::map<std::uint16_t, TopicSummary> topics;
  auto topic_of = [&](std::uint16_t id) -> TopicSummary& {
    auto& t = topics[id];
    const auto ch = m.channels.find(id);
    if (ch != m.channels.end() && t.topic.empty()) {
      t.topic = ch->second.topic;
      t.message_encoding = ch->second.message_encoding;
      t.metadata = ch->second.metadata;
      const auto sc = m.schemas.find(ch->second.schema_id);
      if (sc != m.schemas.end()) {
        t.schema_name = sc->second.name;
        t.schema_encoding = sc->second.encoding;
      }
    }
    return t;
  };
  bool from_index = false;
  if (m.index_ok && m.stats.present) {
    // Per-channel first/last times come from the small MessageIndex records; chunks stay untouched.
    from_index = true;
    for (const auto& ci : m.chunk_indexes) {
      out.compression[ci.compression.empty() ? "none" : ci.compression]++;
      out.compressed_bytes += ci.compressed_size;
      out.uncompressed_bytes += ci.uncompressed_size;
      for (const auto& [id, off] : ci.index_offsets) {
        In rec(m.bytes(off, detail::kRecordPrefix));
        const std::uint8_t op = rec.u8();
        const std::uint64_t len = rec.u64();
        In body(m.bytes(off + detail::kRecordPrefix, len));
        if (!rec.ok() || op != detail::kMessageIndex || !body.ok()) {
          from_index = false;
          break;
        }
        body.u16();
        In list(body.take(body.u32()));
        auto& t = topic_of(id);
        while (list.ok() && list.left() >= 16) {
          const std::uint64_t ts = list.u64();
          list.u64();
          if (t.count == 0 || ts < t.first_log_time_ns) t.first_log_time_ns = ts;
          if (t.count == 0 || ts > t.last_log_time_ns) t.last_log_time_ns = ts;
          ++t.count;
        }
      }
      if (!from_index) break;
    }
    if (from_index) {
      out.indexed = true;
      out.message_count = m.stats.message_count;
      out.chunk_count = m.stats.chunk_count;
      out.start_time_ns = m.stats.start_ns;
      out.end_time_ns = m.stats.end_ns;
      for (const auto& [id, n] : m.stats.per_channel) topic_of(id).count = n;
    }
  }
  if (!from_index) {
    topics.clear();
    out.compression.clear();
    out.compressed_bytes = out.uncompressed_bytes = 0;
    bool any = false;
    const ScanResult r = scan([&](const MessageView& v) {
      auto& t = topic_of(v.channel->id);
      if (t.count == 0 || v.log_time_ns < t.first_log_time_ns) t.first_log_time_ns = v.log_time_ns;
      if (t.count == 0 || v.log_time_ns > t.last_log_time_ns) t.last_log_time_ns = v.log_time_ns;
      ++t.count;
      if (!any || v.log_time_ns < out.start_time_ns) out.start_time_ns = v.log_time_ns;
      if (!any || v.log_time_ns > out.end_time_ns) out.end_time_ns = v.log_time_ns;
      any = true;
      return true;
    });
    out.message_count = r.messages;
    out.chunk_count = r.chunks;
    out.bad_chunks = r.bad_chunks;
    out.compression = m.scan_compression;
    out.compressed_bytes = m.scan_compressed;
    out.uncompressed_bytes = m.scan_uncompressed;
    if (!r.complete || r.bad_chunks > 0) out.error = r.error;
  }
  for (const auto& [id, ch] : m.channels) topic_of(id);
  out.profile = m.profile;
  out.library = m.library;
  out.complete = m.footer_ok && m.index_ok;
  if (out.complete) out.status = "complete";
  else if (m.footer_ok) out.status = "complete, not indexed (" + m.index_error + ")";
  else out.status = "unfinished: no footer/summary (interrupted recording; `efctl recover` writes an indexed copy)";
  if (out.end_time_ns > out.start_time_ns) out.duration_s = static_cast<double>(out.end_time_ns - out.start_time_ns) * 1e-9;
  for (auto& [id, t] : topics) {
    if (t.count >= 2 && t.last_log_time_ns > t.first_log_time_ns)
      t.rate_hz = static_cast<double>(t.count - 1) / (static_cast<double>(t.last_log_time_ns - t.first_log_time_ns) * 1e-9);
    out.topics.push_back(t);
  }
  std::sort(out.topics.begin(), out.topics.end(), [](const auto& a, const auto& b) { return a.topic < b.topic; });
  return out;
}

Info info(const std::string& path) {
  Reader r;
  std::string error;
  if (!r.open(path, error)) {
    Info out;
    out.error = error;
    out.status = "unreadable";
    return out;
  }
  return r.info();
}

}  // namespace edgeflight::mcap
