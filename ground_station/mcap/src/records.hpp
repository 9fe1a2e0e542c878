#pragma once
// Internal: MCAP record opcodes, little-endian field encoding and bounds-checked decoding.
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "edgeflight/mcap/mcap.hpp"

namespace edgeflight::mcap::detail {

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09, kAttachmentIndex = 0x0A,
  kStatistics = 0x0B, kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F
};

inline constexpr std::size_t kRecordPrefix = 9;        // opcode + uint64 length
inline constexpr std::size_t kFooterRecord = 9 + 20;   // summary_start, summary_offset_start, crc
// A chunk claiming more than this is treated as corrupt instead of being allocated.
inline constexpr std::uint64_t kMaxChunkBytes = 1ull << 31;

// One Chunk Index record of the summary section: written per closed chunk, read to seek.
struct ChunkIndexEntry {
  std::uint64_t start_ns = 0, end_ns = 0, offset = 0, length = 0;
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  std::uint64_t index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> data);  // crc 0 = start
inline std::uint32_t crc32(std::span<const std::uint8_t> data) { return crc32_update(0, data); }

class Out {
 public:
  explicit Out(std::vector<std::uint8_t>& b) : b_(b) {}
  void u8(std::uint8_t v) { b_.push_back(v); }
  void u16(std::uint16_t v) { le(v); }
  void u32(std::uint32_t v) { le(v); }
  void u64(std::uint64_t v) { le(v); }
  void bytes(std::span<const std::uint8_t> d) { b_.insert(b_.end(), d.begin(), d.end()); }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b_.insert(b_.end(), s.begin(), s.end());
  }
  void string_map(const Metadata& m) {
    const std::size_t at = begin_u32();
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
    end_u32(at);
  }
  // Length-prefixed sections: reserve, write, then patch the byte length.
  std::size_t begin_record(std::uint8_t op) {
    u8(op);
    const std::size_t at = b_.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) { patch<std::uint64_t>(at, b_.size() - at - 8); }
  std::size_t begin_u32() {
    const std::size_t at = b_.size();
    u32(0);
    return at;
  }
  void end_u32(std::size_t at) { patch<std::uint32_t>(at, static_cast<std::uint32_t>(b_.size() - at - 4)); }

 private:
  template <class T>
  void le(T v) {
    for (std::size_t k = 0; k < sizeof(T); ++k) b_.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  template <class T>
  void patch(std::size_t at, std::uint64_t v) {
    for (std::size_t k = 0; k < sizeof(T); ++k) b_[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
  }
  std::vector<std::uint8_t>& b_;
};

// Bounds-checked cursor: any read past the end sets ok() false and returns zeros.
class In {
 public:
  In(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  explicit In(std::span<const std::uint8_t> s) : p_(s.data()), n_(s.size()) {}
  bool ok() const { return ok_; }
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return n_ - pos_; }
  std::uint8_t u8() { return le<std::uint8_t>(); }
  std::uint16_t u16() { return le<std::uint16_t>(); }
  std::uint32_t u32() { return le<std::uint32_t>(); }
  std::uint64_t u64() { return le<std::uint64_t>(); }
  std::span<const std::uint8_t> take(std::uint64_t n) {
    if (!ok_ || n > left()) {
      ok_ = false;
      return {};
    }
    const std::span<const std::uint8_t> s(p_ + pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  std::string str() {
    const auto s = take(u32());
    return std::string(reinterpret_cast<const char*>(s.data()), s.size());
  }
  Metadata string_map() {
    Metadata m;
    In sub(take(u32()));
    while (ok_ && sub.ok() && sub.left() > 0) {
      std::string k = sub.str();
      std::string v = sub.str();
      if (sub.ok()) m[std::move(k)] = std::move(v);
    }
    if (!sub.ok()) ok_ = false;
    return m;
  }

 private:
  template <class T>
  T le() {
    if (!ok_ || sizeof(T) > left()) {
      ok_ = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < sizeof(T); ++k) v |= static_cast<std::uint64_t>(p_[pos_ + k]) << (8 * k);
    pos_ += sizeof(T);
    return static_cast<T>(v);
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

bool compress(Compression c, int zstd_level, std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out,
              std::string& error);
// `name` as stored in the chunk ("", "zstd", "lz4"); out is resized to `uncompressed_size`.
bool decompress(std::string_view name, std::span<const std::uint8_t> in, std::uint64_t uncompressed_size,
                std::vector<std::uint8_t>& out, std::string& error);

}  // namespace edgeflight::mcap::detail
