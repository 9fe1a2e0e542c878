#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>

#include "records.hpp"

namespace edgeflight::mcap {

using detail::ChunkIndexEntry;
using detail::In;

namespace {

struct Statistics {
  bool present = false;
  std::uint64_t message_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint32_t attachment_count = 0, metadata_count = 0;
  std::uint64_t start_ns = 0, end_ns = 0;
  std::map<std::uint16_t, std::uint64_t> per_channel;
};

Statistics parse_statistics(std::span<const std::uint8_t> body) {
  Statistics stats;
  In b(body);
  stats.message_count = b.u64();
  b.u16();
  b.u32();
  stats.attachment_count = b.u32();
  stats.metadata_count = b.u32();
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
  return stats;
}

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

bool parse_metadata(std::span<const std::uint8_t> body, MetadataRecord& m) {
  In in(body);
  m.name = in.str();
  m.metadata = in.string_map();
  return in.ok() && in.left() == 0;
}

// Framing errors return false; a CRC that does not match keeps the record with crc_ok false.
bool parse_attachment(std::span<const std::uint8_t> body, AttachmentRecord& a) {
  In in(body);
  a.log_time_ns = in.u64();
  a.create_time_ns = in.u64();
  a.name = in.str();
  a.media_type = in.str();
  const auto d = in.take(in.u64());
  const std::size_t crc_at = in.pos();
  a.crc = in.u32();
  if (!in.ok() || in.left() != 0) return false;
  a.data.assign(d.begin(), d.end());
  a.data_size = d.size();
  a.crc_ok = a.crc == 0 || detail::crc32(body.first(crc_at)) == a.crc;
  return true;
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


// A chunk the read will open, found through the summary or by scanning.
struct ChunkSite {
  std::uint64_t offset = 0;                // of the chunk record
  std::span<const std::uint8_t> body;      // empty: the record could not be framed
  std::uint64_t start_ns = 0;
  std::int64_t indexed_messages = -1;      // messages its MessageIndex records list (-1: unknown)
  bool have_index_records = false;
  // Damaged bytes follow the chunk where its MessageIndex records are: if the chunk is damaged
  // too, its count may be short (unless those bytes were its own tail, cut off by a length
  // field that was too small).
  bool index_maybe_partial = false;
  bool tail_in_stretch = false;            // the damaged bytes right after it were attributed to it
  std::string framing_problem;             // set when the record itself is unusable
};

std::string offset_text(std::uint64_t off) { return "offset " + std::to_string(off); }

// Entries of a MessageIndex record body (16 bytes each); -1 when malformed.
std::int64_t message_index_entries(std::span<const std::uint8_t> body) {
  In b(body);
  b.u16();
  const std::uint32_t n = b.u32();
  if (!b.ok() || n % 16 != 0 || b.left() != n) return -1;
  return static_cast<std::int64_t>(n / 16);
}

// A chunk record recognised by its shape alone: opcode, a length that fits, and header fields
// that add up to exactly that length with a known compression. Used to find the next chunk after
// a record whose framing is damaged.
bool looks_like_chunk(std::span<const std::uint8_t> file, std::uint64_t at) {
  if (at + detail::kRecordPrefix > file.size() || file[at] != detail::kChunk) return false;
  In in(file.subspan(at + 1));
  const std::uint64_t len = in.u64();
  if (!in.ok() || len > in.left() || len < 8 + 8 + 8 + 4 + 4 + 8) return false;
  In b(file.subspan(at + detail::kRecordPrefix, len));
  b.u64();
  b.u64();
  b.u64();
  b.u32();
  const auto comp = b.take(std::min<std::uint64_t>(b.u32(), 16));
  const std::string_view name(reinterpret_cast<const char*>(comp.data()), comp.size());
  if (!b.ok() || !(name.empty() || name == "zstd" || name == "lz4")) return false;
  const std::uint64_t records = b.u64();
  return b.ok() && records == b.left();
}

bool looks_like_data_end(std::span<const std::uint8_t> file, std::uint64_t at) {
  if (at + detail::kRecordPrefix + 4 > file.size() || file[at] != detail::kDataEnd) return false;
  In in(file.subspan(at + 1));
  return in.u64() == 4;
}

// The first position at or after `from` where a chunk (or the data end) starts; file.size() if none.
std::uint64_t find_resync_point(std::span<const std::uint8_t> file, std::uint64_t from) {
  for (std::uint64_t p = from; p < file.size(); ++p) {
    const std::uint8_t b = file[p];
    if ((b == detail::kChunk && looks_like_chunk(file, p)) || (b == detail::kDataEnd && looks_like_data_end(file, p)))
      return p;
  }
  return file.size();
}

// A run of intact MessageIndex records that ends exactly at `end`, starting somewhere in
// [from, end): returns its start and the entries it lists, or {end, -1}.
std::pair<std::uint64_t, std::int64_t> index_run_before(std::span<const std::uint8_t> file, std::uint64_t from,
                                                        std::uint64_t end) {
  for (std::uint64_t q = from; q < end; ++q) {
    if (file[q] != detail::kMessageIndex) continue;
    std::int64_t n = 0;
    std::uint64_t r = q;
    while (r < end) {
      if (r + detail::kRecordPrefix > end || file[r] != detail::kMessageIndex) break;
      In in(file.subspan(r + 1));
      const std::uint64_t len = in.u64();
      if (len > end - r - detail::kRecordPrefix) break;
      const std::int64_t e = message_index_entries(file.subspan(r + detail::kRecordPrefix, len));
      if (e < 0) break;
      n += e;
      r += detail::kRecordPrefix + len;
    }
    if (r == end) return {q, n};
  }
  return {end, -1};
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
  // Where the summary's MetadataIndex / AttachmentIndex records say the records are: offset, length.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> metadata_sites, attachment_sites;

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
        stats = parse_statistics(body);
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
      } else if (op == detail::kMetadataIndex || op == detail::kAttachmentIndex) {
        In b(body);
        const std::uint64_t offset = b.u64();
        const std::uint64_t length = b.u64();
        if (b.ok()) (op == detail::kMetadataIndex ? metadata_sites : attachment_sites).emplace_back(offset, length);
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

  void locate_by_index(std::vector<ChunkSite>& sites, ReadReport& r) const;
  void locate_by_scan(std::vector<ChunkSite>& sites, std::vector<RawMessage>& loose, ReadReport& r,
                      FileRecords* found = nullptr) const;
  // The record of `op` the summary points at, framed by its own prefix and the index's length.
  std::span<const std::uint8_t> indexed_record(std::uint64_t offset, std::uint64_t length, std::uint8_t op) const {
    In rec(bytes(offset, detail::kRecordPrefix));
    const std::uint8_t got = rec.u8();
    const std::uint64_t len = rec.u64();
    if (!rec.ok() || got != op || length < detail::kRecordPrefix || len != length - detail::kRecordPrefix) return {};
    return bytes(offset + detail::kRecordPrefix, len);
  }
  // Adds the Metadata or Attachment record `body` (at `offset`) to `found`; false when it is malformed.
  static void take_record(std::uint8_t op, std::span<const std::uint8_t> body, std::uint64_t offset, FileRecords& found);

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


// Finds every chunk through the summary's chunk index; MessageIndex records say what each held.
void Reader::Impl::locate_by_index(std::vector<ChunkSite>& sites, ReadReport& r) const {
  const std::span<const std::uint8_t> file(data, size);
  for (const auto& ci : chunk_indexes) {
    ChunkSite s;
    s.offset = ci.offset;
    s.start_ns = ci.start_ns;
    std::int64_t n = 0;
    for (const auto& [id, off] : ci.index_offsets) {
      In rec(bytes(off, detail::kRecordPrefix));
      const std::uint8_t op = rec.u8();
      const std::uint64_t len = rec.u64();
      const std::int64_t e = rec.ok() && op == detail::kMessageIndex
                                 ? message_index_entries(bytes(off + detail::kRecordPrefix, len))
                                 : -1;
      if (e < 0 || n < 0) n = -1;
      else n += e;
    }
    s.indexed_messages = n;
    s.have_index_records = !ci.index_offsets.empty();
    if (ci.length < detail::kRecordPrefix || bytes(ci.offset, ci.length).empty()) {
      s.framing_problem = "the chunk index points outside the file";
    } else if (file[ci.offset] != detail::kChunk) {
      s.framing_problem = "the chunk index points at a record that is not a chunk";
    } else {
      In rec(bytes(ci.offset + 1, 8));
      if (rec.u64() != ci.length - detail::kRecordPrefix) {
        r.problems.push_back("chunk at " + offset_text(ci.offset) + ": damaged length field (the index's length is used)");
      }
      s.body = bytes(ci.offset + detail::kRecordPrefix, ci.length - detail::kRecordPrefix);
    }
    sites.push_back(std::move(s));
  }
}

// Walks the records from the start. After a record whose framing is damaged it goes on at the next
// record shaped like a chunk; the MessageIndex records met after a chunk say what it held.
void Reader::Impl::take_record(std::uint8_t op, std::span<const std::uint8_t> body, std::uint64_t offset,
                               FileRecords& found) {
  if (op == detail::kMetadata) {
    MetadataRecord md;
    md.offset = offset;
    if (parse_metadata(body, md)) found.metadata.push_back(std::move(md));
    else found.problems.push_back("malformed metadata record at " + offset_text(offset) + ": skipped");
    return;
  }
  AttachmentRecord a;
  a.offset = offset;
  if (!parse_attachment(body, a)) {
    found.problems.push_back("malformed attachment record at " + offset_text(offset) + ": skipped");
    return;
  }
  if (!a.crc_ok)
    found.problems.push_back("attachment '" + a.name + "' at " + offset_text(offset) + ": CRC mismatch (its data is damaged)");
  found.attachments.push_back(std::move(a));
}

void Reader::Impl::locate_by_scan(std::vector<ChunkSite>& sites, std::vector<RawMessage>& loose, ReadReport& r,
                                  FileRecords* found) const {
  const std::span<const std::uint8_t> file(data, size);
  auto note = [&r](std::string e) { r.problems.push_back(std::move(e)); };
  // MessageIndex records belong to the chunk right before them. A run of them after anything
  // else means the record before was a chunk whose opcode is damaged: what they list is lost.
  std::uint8_t previous_op = 0;
  bool orphan_run = false;
  // A damaged stretch [from, to): attributed to the chunk before it when that chunk has not met
  // its MessageIndex records yet (its own framing is what broke), else it is a damaged chunk of its own.
  auto damaged_stretch = [&](std::uint64_t from, std::uint64_t to, const std::string& why) {
    const auto [run_at, run_n] = index_run_before(file, from, to);
    if (previous_op == detail::kChunk && !sites.empty() && !sites.back().have_index_records &&
        sites.back().framing_problem.empty()) {
      ChunkSite& prev = sites.back();
      prev.indexed_messages = run_n;
      prev.have_index_records = run_n >= 0;
      prev.tail_in_stretch = true;
      note("records after the chunk at " + offset_text(prev.offset) + " are damaged (" + why + "); skipped " +
           std::to_string(to - from) + " bytes to " + offset_text(to));
      return;
    }
    const bool after_chunk_records = previous_op == detail::kChunk && !sites.empty();
    if (file[from] != detail::kChunk && after_chunk_records && run_at - from > 64) {
      // Where the chunk's MessageIndex records are: damaged index records of it, or a chunk whose
      // opcode is damaged. Nothing tells which, so the loss (if any) is not counted.
      sites.back().index_maybe_partial = true;
      r.lost_uncounted = true;
      note("damaged records at " + offset_text(from) + " after the chunk at " + offset_text(sites.back().offset) + " (" +
           why + "); skipped " + std::to_string(to - from) + " bytes to " + offset_text(to) +
           ": they may have held a chunk");
    } else if (file[from] == detail::kChunk || run_at - from > 64) {
      ChunkSite s;
      s.offset = from;
      s.indexed_messages = run_n;
      s.have_index_records = run_n >= 0;
      s.framing_problem = why;
      sites.push_back(std::move(s));
    } else {
      if (previous_op == detail::kChunk && !sites.empty()) sites.back().index_maybe_partial = true;
      note("damaged record at " + offset_text(from) + " (" + why + "); skipped " + std::to_string(to - from) +
           " bytes to " + offset_text(to));
    }
  };
  std::uint64_t at = sizeof(detail::kMagic);
  bool first = true;
  // The summary met in the scan (after DataEnd). Trusted only when the footer's CRC matches it
  // where it really starts: then only its position is off (bytes were removed or added before
  // it), and its Statistics still say how many messages were written.
  std::uint64_t summary_at = 0;
  Statistics scanned_stats;
  while (true) {
    if (at >= size) {
      note("unfinished: the file ends at " + offset_text(at) + " without a footer");
      break;
    }
    In in(file.subspan(at));
    const std::uint8_t op = in.u8();
    const std::uint64_t len = in.u64();
    const bool known_op = op >= detail::kHeader && op <= detail::kDataEnd;
    if (!in.ok() || !known_op || len > in.left()) {
      const std::string why = !in.ok() ? "a truncated record prefix"
                              : !known_op ? "unknown opcode " + std::to_string(op)
                                          : "its length claims " + std::to_string(len) + " bytes, " +
                                                std::to_string(in.left()) + " are left";
      const std::uint64_t next = find_resync_point(file, at + 1);
      if (next >= size) {
        // Nothing readable follows: the file was cut here (or the rest is damaged beyond use).
        if (!sites.empty() && !sites.back().have_index_records && sites.back().framing_problem.empty() &&
            op == detail::kMessageIndex) {
          note("unfinished: the MessageIndex records after the chunk at " + offset_text(sites.back().offset) +
               " are cut off");
        } else {
          note("unfinished: record at " + offset_text(at) + " is cut off or damaged (" + why + "); " +
               std::to_string(size - at) + " bytes at the end are unreadable");
          r.lost_uncounted = true;
        }
        break;
      }
      damaged_stretch(at, next, why);
      previous_op = 0;
      at = next;
      continue;
    }
    const auto body = file.subspan(at + detail::kRecordPrefix, len);
    const std::uint64_t record_at = at;
    at += detail::kRecordPrefix + len;
    r.end_offset = at;
    const std::uint8_t op_before = previous_op;
    previous_op = op == detail::kMessageIndex && op_before == detail::kChunk ? detail::kChunk : op;
    if (op != detail::kMessageIndex) orphan_run = false;
    if (first && op != detail::kHeader) note("the first record is not a Header");
    first = false;
    switch (op) {
      case detail::kHeader: {
        In h(body);
        profile = h.str();
        library = h.str();
        break;
      }
      case detail::kChunk: {
        ChunkSite s;
        s.offset = record_at;
        s.body = body;
        In h(body);
        s.start_ns = h.u64();
        sites.push_back(std::move(s));
        break;
      }
      case detail::kMessageIndex: {
        const std::int64_t e = message_index_entries(body);
        if (op_before != detail::kChunk) {
          if (!orphan_run) {
            ++r.damaged_chunks;
            // The unreadable record right before was most likely that chunk: a message it
            // seemed to be is not one.
            if (op_before == detail::kMessage && !loose.empty()) loose.pop_back();
            note("MessageIndex records at " + offset_text(record_at) +
                 " follow no chunk: the record before them is a damaged chunk");
          }
          orphan_run = true;
          previous_op = detail::kMessageIndex;
          if (e >= 0) r.lost_messages += static_cast<std::uint64_t>(e);
          else r.lost_uncounted = true;
          break;
        }
        if (sites.empty()) break;
        ChunkSite& c = sites.back();
        if (!c.have_index_records) c.indexed_messages = 0;
        c.have_index_records = true;
        if (e < 0 || c.indexed_messages < 0) c.indexed_messages = -1;
        else c.indexed_messages += e;
        break;
      }
      case detail::kSchema: {
        // The scan runs when the summary failed its check: its copy of a record never replaces the
        // data section's (a flipped bit there would rename a type for every reader).
        SchemaRecord sc;
        if (!parse_schema(body, sc)) note("malformed schema record at " + offset_text(record_at));
        else if (summary_at == 0) schemas[sc.id] = std::move(sc);
        else schemas.emplace(sc.id, std::move(sc));
        break;
      }
      case detail::kChannel: {
        ChannelRecord c;
        if (!parse_channel(body, c)) note("malformed channel record at " + offset_text(record_at));
        else if (summary_at == 0) channels[c.id] = std::move(c);
        else channels.emplace(c.id, std::move(c));
        break;
      }
      case detail::kMessage: {
        RawMessage m;
        if (parse_message(body, m)) loose.push_back(m);
        else {
          note("malformed message record at " + offset_text(record_at));
          ++r.lost_messages;
        }
        break;
      }
      case detail::kDataEnd:
        summary_at = at;
        break;
      case detail::kStatistics:
        if (summary_at != 0) scanned_stats = parse_statistics(body);
        break;
      case detail::kFooter:
        if (size - at == sizeof(detail::kMagic) && std::memcmp(data + at, detail::kMagic, sizeof(detail::kMagic)) == 0) {
          r.complete = true;
          r.end_offset = size;
          In f(body);
          f.u64();
          f.u64();
          const std::uint32_t crc = f.u32();
          if (f.ok() && crc != 0 && summary_at != 0 && scanned_stats.present && record_at + 25 > summary_at &&
              detail::crc32(file.subspan(summary_at, record_at + 25 - summary_at)) == crc) {
            r.expected_known = true;
            r.expected_messages = scanned_stats.message_count;
          }
        } else {
          note("the footer is not followed by the closing magic");
        }
        return;
      case detail::kMetadata:
      case detail::kAttachment:
        // Only those of the data section: the summary repeats no such record.
        if (found != nullptr && summary_at == 0) take_record(op, body, record_at, *found);
        break;
      default:
        break;  // summary records: nothing to deliver
    }
  }
}

ReadReport Reader::read(const MessageCallback& on_message, const ReadOptions& options) const {
  const auto& m = *impl_;
  ReadReport r;
  if (m.data == nullptr) {
    r.error = "file is not open";
    r.problems.push_back(r.error);
    return r;
  }
  r.ok = true;
  m.scan_compression.clear();
  m.scan_compressed = m.scan_uncompressed = 0;
  std::vector<ChunkSite> sites;
  std::vector<RawMessage> loose;
  if (options.use_index && m.index_ok) {
    r.used_index = true;
    r.complete = true;
    r.end_offset = m.size;
    m.locate_by_index(sites, r);
  } else {
    if (m.footer_ok && !m.index_error.empty()) r.problems.push_back("summary not used: " + m.index_error);
    m.locate_by_scan(sites, loose, r);
  }
  if (m.stats.present && m.index_ok && r.used_index) {
    r.expected_known = true;
    r.expected_messages = m.stats.message_count;
  }
  auto report_problem = [&](std::string e) {
    r.problems.push_back(std::move(e));
  };
  // Problems met while locating go out first, in the order met.
  std::size_t told = 0;
  auto tell = [&] {
    for (; told < r.problems.size(); ++told)
      if (options.on_problem) options.on_problem(r.problems[told]);
  };
  tell();

  if (options.log_time_order) {
    std::stable_sort(sites.begin(), sites.end(), [](const ChunkSite& a, const ChunkSite& b) { return a.start_ns < b.start_ns; });
  }
  struct Pending {
    RawMessage raw;
    std::vector<std::uint8_t> data;
  };
  std::vector<Pending> pending;
  std::set<std::uint16_t> unknown_channels;
  auto in_window = [&](std::uint64_t t) { return t >= options.start_ns && t < options.end_ns; };
  // Delivers one message; false when the callback asked to stop.
  auto deliver = [&](const RawMessage& raw, std::span<const std::uint8_t> payload) {
    const auto ch = m.channels.find(raw.channel);
    if (ch == m.channels.end()) {
      ++r.lost_messages;
      if (unknown_channels.insert(raw.channel).second)
        report_problem("messages on channel " + std::to_string(raw.channel) + ", which has no readable Channel record, are skipped");
      return true;
    }
    MessageView v;
    v.channel = &ch->second;
    const auto sc = m.schemas.find(ch->second.schema_id);
    v.schema = sc == m.schemas.end() ? nullptr : &sc->second;
    v.sequence = raw.sequence;
    v.log_time_ns = raw.log_ns;
    v.publish_time_ns = raw.publish_ns;
    v.data = payload;
    ++r.messages;
    if (on_message && !on_message(v)) {
      r.stopped_by_callback = true;
      return false;
    }
    return true;
  };
  auto emit_until = [&](std::uint64_t limit) {
    std::stable_sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) { return a.raw.log_ns < b.raw.log_ns; });
    std::size_t n = 0;
    bool go_on = true;
    for (; n < pending.size() && pending[n].raw.log_ns < limit; ++n) {
      if (!deliver(pending[n].raw, pending[n].data)) {
        go_on = false;
        break;
      }
    }
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(go_on ? n : pending.size()));
    return go_on;
  };
  auto take = [&](const RawMessage& raw) {
    if (!in_window(raw.log_ns)) return true;
    if (!options.log_time_order) return deliver(raw, raw.data);
    Pending p;
    p.raw = raw;
    p.data.assign(raw.data.begin(), raw.data.end());
    pending.push_back(std::move(p));
    return true;
  };
  for (const auto& raw : loose)
    if (!take(raw)) return r;

  auto lose_chunk = [&](const ChunkSite& s, const std::string& why, std::uint64_t delivered, bool header_malformed = false) {
    ++r.damaged_chunks;
    std::string held;
    const bool partial = s.index_maybe_partial || (s.tail_in_stretch && !header_malformed);
    if (s.indexed_messages >= 0 && partial) {
      r.lost_uncounted = true;
      r.lost_messages += static_cast<std::uint64_t>(s.indexed_messages) > delivered ? static_cast<std::uint64_t>(s.indexed_messages) - delivered : 0;
      held = "at least " + std::to_string(s.indexed_messages) + " messages skipped (its index records are damaged too)";
    } else if (s.indexed_messages >= 0) {
      const auto lost = static_cast<std::uint64_t>(s.indexed_messages) > delivered ? s.indexed_messages - static_cast<std::int64_t>(delivered) : 0;
      r.lost_messages += static_cast<std::uint64_t>(lost);
      held = std::to_string(lost) + " messages skipped";
    } else {
      r.lost_uncounted = true;
      held = "the number of messages it held is unknown";
    }
    report_problem("damaged chunk at " + offset_text(s.offset) + ": " + why + "; " + held);
  };

  std::vector<std::uint8_t> chunk_buf;
  for (const auto& s : sites) {
    tell();
    if (options.log_time_order && !emit_until(s.start_ns)) return r;
    if (!s.framing_problem.empty()) {
      lose_chunk(s, s.framing_problem, 0);
      continue;
    }
    ChunkHeader h;
    std::string error;
    if (!Impl::open_chunk(s.body, h, chunk_buf, error)) {
      lose_chunk(s, error, 0, error == "malformed chunk header");
      continue;
    }
    ++r.chunks;
    m.scan_compression[h.compression.empty() ? "none" : h.compression]++;
    m.scan_compressed += h.records.size();
    m.scan_uncompressed += chunk_buf.size();
    In c(chunk_buf);
    std::uint64_t got = 0;
    bool broken = false;
    while (c.left() > 0) {
      const std::uint64_t inner_at = c.pos();
      const std::uint8_t iop = c.u8();
      const auto ibody = c.take(c.u64());
      if (!c.ok()) {
        lose_chunk(s, "malformed record inside it at +" + std::to_string(inner_at), got);
        --r.chunks;
        broken = true;
        break;
      }
      if (iop == detail::kSchema) {
        SchemaRecord sc;
        if (parse_schema(ibody, sc)) m.schemas[sc.id] = std::move(sc);
      } else if (iop == detail::kChannel) {
        ChannelRecord ch;
        if (parse_channel(ibody, ch)) m.channels[ch.id] = std::move(ch);
      } else if (iop == detail::kMessage) {
        RawMessage raw;
        if (!parse_message(ibody, raw)) {
          ++r.lost_messages;
          report_problem("malformed message inside the chunk at " + offset_text(s.offset));
          continue;
        }
        ++got;
        if (!take(raw)) return r;
      }
    }
    if (!broken && s.indexed_messages >= 0 && got != static_cast<std::uint64_t>(s.indexed_messages)) {
      report_problem("chunk at " + offset_text(s.offset) + " holds " + std::to_string(got) + " messages, its index lists " +
                     std::to_string(s.indexed_messages));
    }
  }
  if (options.log_time_order) emit_until(UINT64_MAX);
  tell();
  if (r.expected_known && options.start_ns == 0 && options.end_ns == UINT64_MAX && !r.stopped_by_callback &&
      r.messages <= r.expected_messages && r.messages + r.lost_messages != r.expected_messages) {
    // The (CRC-checked) summary counts what was written: loss nothing else accounted for, or
    // damaged parts whose own index records over-counted, is settled by it.
    if (r.messages + r.lost_messages < r.expected_messages)
      report_problem("the summary counts " + std::to_string(r.expected_messages) + " messages, " +
                     std::to_string(r.messages) + " were readable");
    r.lost_messages = r.expected_messages - r.messages;
    r.lost_uncounted = false;
    tell();
  }
  if (!r.problems.empty()) r.error = r.problems.front();
  return r;
}
bool Reader::has_index() const { return impl_->index_ok; }

FileRecords Reader::records() const {
  const auto& m = *impl_;
  FileRecords out;
  if (m.data == nullptr) {
    out.problems.push_back("file is not open");
    return out;
  }
  // The index is followed only when it lists as many records as the (CRC-checked) statistics count.
  if (m.index_ok && m.stats.present && m.metadata_sites.size() == m.stats.metadata_count &&
      m.attachment_sites.size() == m.stats.attachment_count) {
    bool intact = true;
    for (const auto& [op, list] : {std::pair{detail::kMetadata, &m.metadata_sites},
                                   std::pair{detail::kAttachment, &m.attachment_sites}}) {
      for (const auto& [offset, length] : *list) {
        const auto body = m.indexed_record(offset, length, op);
        const std::size_t before = out.metadata.size() + out.attachments.size();
        if (!body.empty()) Impl::take_record(op, body, offset, out);
        if (out.metadata.size() + out.attachments.size() == before) intact = false;
      }
    }
    if (intact) {
      out.used_index = true;
      return out;
    }
    out = FileRecords{};
    out.problems.push_back("the summary's metadata/attachment index points at damaged records: the file is scanned");
  }
  std::vector<ChunkSite> sites;
  std::vector<RawMessage> loose;
  ReadReport scan;
  m.locate_by_scan(sites, loose, scan, &out);
  return out;
}

const std::map<std::uint16_t, SchemaRecord>& Reader::schemas() const { return impl_->schemas; }
const std::map<std::uint16_t, ChannelRecord>& Reader::channels() const { return impl_->channels; }

Info Reader::info(bool quick) const {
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
  auto span_of = [](TopicSummary& t, std::uint64_t ts) {
    if (t.count == 0 || ts < t.first_log_time_ns) t.first_log_time_ns = ts;
    if (t.count == 0 || ts > t.last_log_time_ns) t.last_log_time_ns = ts;
    ++t.count;
  };
  bool from_index = false;
  if (quick && m.index_ok && m.stats.present) {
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
          span_of(t, list.u64());
          list.u64();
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
    ReadOptions ro;
    ro.log_time_order = false;  // counting needs no order; nothing is buffered
    const ReadReport r = read([&](const MessageView& v) {
      span_of(topic_of(v.channel->id), v.log_time_ns);
      if (!any || v.log_time_ns < out.start_time_ns) out.start_time_ns = v.log_time_ns;
      if (!any || v.log_time_ns > out.end_time_ns) out.end_time_ns = v.log_time_ns;
      any = true;
      return true;
    }, ro);
    out.verified = true;
    out.indexed = r.used_index;
    out.message_count = r.messages;
    out.chunk_count = r.chunks;
    out.damaged_chunks = r.damaged_chunks;
    out.lost_messages = r.lost_messages;
    out.lost_uncounted = r.lost_uncounted;
    out.problems = r.problems;
    out.compression = m.scan_compression;
    out.compressed_bytes = m.scan_compressed;
    out.uncompressed_bytes = m.scan_uncompressed;
    if (!r.problems.empty()) out.error = r.error;
  }
  for (const auto& [id, ch] : m.channels) topic_of(id);
  FileRecords found = records();
  out.metadata = std::move(found.metadata);
  for (auto& a : found.attachments) {
    if (!a.crc_ok) ++out.damaged_attachments;
    a.data.clear();
    a.data.shrink_to_fit();
    out.attachments.push_back(std::move(a));
  }
  for (auto& p : found.problems) out.problems.push_back(std::move(p));
  out.profile = m.profile;
  out.library = m.library;
  out.complete = m.footer_ok && m.index_ok;
  const bool damaged = out.damaged_chunks > 0 || out.lost_messages > 0 || out.lost_uncounted || out.damaged_attachments > 0;
  if (out.complete) out.status = "complete";
  else if (m.footer_ok) out.status = "complete, not indexed (" + m.index_error + ")";
  else out.status = "unfinished: no footer/summary (interrupted recording; `efctl recover` writes an indexed copy)";
  if (damaged) out.status = "damaged (" + out.status + ")";
  if (out.end_time_ns > out.start_time_ns) out.duration_s = static_cast<double>(out.end_time_ns - out.start_time_ns) * 1e-9;
  for (auto& [id, t] : topics) {
    if (t.count >= 2 && t.last_log_time_ns > t.first_log_time_ns)
      t.rate_hz = static_cast<double>(t.count - 1) / (static_cast<double>(t.last_log_time_ns - t.first_log_time_ns) * 1e-9);
    out.topics.push_back(t);
  }
  std::sort(out.topics.begin(), out.topics.end(), [](const auto& a, const auto& b) { return a.topic < b.topic; });
  return out;
}

Info info(const std::string& path, bool quick) {
  Reader r;
  std::string error;
  if (!r.open(path, error)) {
    Info out;
    out.error = error;
    out.status = "unreadable";
    return out;
  }
  return r.info(quick);
}

}  // namespace edgeflight::mcap
