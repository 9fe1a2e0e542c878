#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <stdexcept>

#include "records.hpp"

namespace edgeflight::mcap {

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::kNone: return "";
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
  }
  return "";
}

Compression parse_compression(std::string_view name) {
  if (name == "none" || name.empty()) return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  throw std::invalid_argument("compression: '" + std::string(name) + "' is not one of zstd, lz4, none");
}

namespace detail {

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> data) {
  // crc32_z takes a size_t length: no 4 GiB limit to split around. It returns 0 for a null buffer
  // whatever the running value, so an empty span keeps the running value here.
  if (data.empty()) return crc;
  return static_cast<std::uint32_t>(::crc32_z(crc, data.data(), data.size()));
}

bool compress(Compression c, int zstd_level, std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out,
              std::string& error) {
  if (c == Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), zstd_level);
    if (ZSTD_isError(n)) {
      error = std::string("zstd: ") + ZSTD_getErrorName(n);
      return false;
    }
    out.resize(n);
    return true;
  }
  if (c == Compression::kLz4) {
    // MCAP's lz4 is the LZ4 *frame* format. Independent blocks keep every decoder happy.
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.blockMode = LZ4F_blockIndependent;
    prefs.frameInfo.contentSize = in.size();
    out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
    if (LZ4F_isError(n)) {
      error = std::string("lz4: ") + LZ4F_getErrorName(n);
      return false;
    }
    out.resize(n);
    return true;
  }
  out.assign(in.begin(), in.end());
  return true;
}

bool decompress(std::string_view name, std::span<const std::uint8_t> in, std::uint64_t uncompressed_size,
                std::vector<std::uint8_t>& out, std::string& error) {
  if (uncompressed_size > kMaxChunkBytes) {
    error = "chunk claims " + std::to_string(uncompressed_size) + " uncompressed bytes";
    return false;
  }
  if (name.empty()) {
    if (in.size() != uncompressed_size) {
      error = "uncompressed chunk size mismatch";
      return false;
    }
    out.assign(in.begin(), in.end());
    return true;
  }
  out.resize(static_cast<std::size_t>(uncompressed_size));
  if (name == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n) || n != out.size()) {
      error = ZSTD_isError(n) ? std::string("zstd: ") + ZSTD_getErrorName(n) : std::string("zstd: size mismatch");
      return false;
    }
    return true;
  }
  if (name == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
      error = "lz4: no decompression context";
      return false;
    }
    std::size_t src_done = 0, dst_done = 0;
    bool ok = true;
    while (src_done < in.size()) {
      std::size_t src_n = in.size() - src_done;
      std::size_t dst_n = out.size() - dst_done;
      const std::size_t hint = LZ4F_decompress(ctx, out.data() + dst_done, &dst_n, in.data() + src_done, &src_n, nullptr);
      if (LZ4F_isError(hint)) {
        error = std::string("lz4: ") + LZ4F_getErrorName(hint);
        ok = false;
        break;
      }
      src_done += src_n;
      dst_done += dst_n;
      if (hint == 0) break;                       // frame finished
      if (src_n == 0 && dst_n == 0) {             // no progress: output full or input exhausted
        error = "lz4: output larger than declared";
        ok = false;
        break;
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (ok && dst_done != out.size()) {
      error = "lz4: size mismatch";
      ok = false;
    }
    return ok;
  }
  error = "unknown compression '" + std::string(name) + "'";
  return false;
}

}  // namespace detail
}  // namespace edgeflight::mcap
