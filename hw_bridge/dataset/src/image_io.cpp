#include "edgeflight/dataset/image_io.hpp"

#include <png.h>

#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>

namespace edgeflight::dataset {
namespace {

constexpr std::size_t kMaxFileBytes = std::size_t{512} << 20;

bool read_file(const std::string& path, std::vector<std::uint8_t>& bytes, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot open";
    return false;
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || static_cast<std::size_t>(size) > kMaxFileBytes) {
    error = path + ": cannot determine size or file too large";
    return false;
  }
  in.seekg(0, std::ios::beg);
  bytes.resize(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    error = path + ": read failed";
    return false;
  }
  return true;
}

bool dims_ok(long long w, long long h, std::string& error) {
  if (w <= 0 || h <= 0 || w > kMaxImageDimension || h > kMaxImageDimension) {
    error = "bad dimensions " + std::to_string(w) + "x" + std::to_string(h) + " (allowed 1.." +
            std::to_string(kMaxImageDimension) + ")";
    return false;
  }
  return true;
}

// ITU-R BT.601 luma, integer, rounded: the same weights libpng uses for rgb_to_gray by default.
inline std::uint8_t luma(unsigned r, unsigned g, unsigned b) {
  return static_cast<std::uint8_t>((6968u * r + 23434u * g + 2366u * b + 16384u) >> 15);
}

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
         (std::uint32_t{p[3]} << 24);
}
std::uint16_t le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

// PGM header tokenizer: whitespace and '#' comments between tokens.
bool pgm_token(const std::uint8_t* data, std::size_t size, std::size_t& pos, long long& value) {
  while (pos < size) {
    if (data[pos] == '#') {
      while (pos < size && data[pos] != '\n' && data[pos] != '\r') ++pos;
    } else if (std::isspace(data[pos])) {
      ++pos;
    } else {
      break;
    }
  }
  if (pos >= size || !std::isdigit(data[pos])) return false;
  value = 0;
  while (pos < size && std::isdigit(data[pos])) {
    value = value * 10 + (data[pos] - '0');
    if (value > 1'000'000'000LL) return false;
    ++pos;
  }
  return true;
}

struct PngError {
  char message[256] = {0};
};

void png_error_fn(png_structp png, png_const_charp msg) {
  auto* err = static_cast<PngError*>(png_get_error_ptr(png));
  if (err != nullptr) std::snprintf(err->message, sizeof(err->message), "%s", msg);
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

struct MemReader {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t pos;
};

void png_mem_read(png_structp png, png_bytep out, png_size_t length) {
  auto* r = static_cast<MemReader*>(png_get_io_ptr(png));
  if (r->pos + length > r->size) png_error(png, "file truncated");
  std::memcpy(out, r->data + r->pos, length);
  r->pos += length;
}

// Writes 8-bit rows of `channels` (1 = gray, 3 = RGB) per pixel.
bool write_png_rows(const std::string& path, int width, int height, int channels,
                    const std::vector<std::uint8_t>& pixels, std::string& error) {
  if (!dims_ok(width, height, error)) {
    error = path + ": " + error;
    return false;
  }
  const std::size_t row_bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  if (pixels.size() != row_bytes * static_cast<std::size_t>(height)) {
    error = path + ": pixel buffer size " + std::to_string(pixels.size()) + " != width*height*channels";
    return false;
  }
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  if (fp == nullptr) {
    error = path + ": cannot open for writing";
    return false;
  }
  PngError err;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    error = path + ": libpng initialisation failed";
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    error = path + ": " + err.message;
    return false;
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    png_write_row(png, pixels.data() + static_cast<std::size_t>(y) * row_bytes);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(fp) != 0) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace

bool decode_pgm(const std::uint8_t* data, std::size_t size, GrayImage& out, std::string& error) {
  if (size < 2 || data[0] != 'P' || (data[1] != '2' && data[1] != '5')) {
    error = "not a P2/P5 PGM";
    return false;
  }
  const bool binary = data[1] == '5';
  std::size_t pos = 2;
  long long w = 0, h = 0, maxval = 0;
  if (!pgm_token(data, size, pos, w) || !pgm_token(data, size, pos, h) || !pgm_token(data, size, pos, maxval)) {
    error = "PGM header truncated or malformed";
    return false;
  }
  if (!dims_ok(w, h, error)) return false;
  if (maxval < 1 || maxval > 65535) {
    error = "PGM maxval " + std::to_string(maxval) + " outside 1..65535";
    return false;
  }
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<std::uint8_t> pixels(n);
  const auto scale = [maxval](long long v) {
    if (v > maxval) v = maxval;
    return static_cast<std::uint8_t>((v * 255 + maxval / 2) / maxval);
  };
  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (pos >= size || !std::isspace(data[pos])) {
      error = "PGM header not followed by whitespace";
      return false;
    }
    ++pos;
    const std::size_t bps = maxval > 255 ? 2 : 1;
    if (size - pos < n * bps) {
      error = "PGM raster truncated (" + std::to_string(size - pos) + " of " + std::to_string(n * bps) + " bytes)";
      return false;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const long long v = bps == 2 ? (static_cast<long long>(data[pos + 2 * i]) << 8) | data[pos + 2 * i + 1]
                                   : static_cast<long long>(data[pos + i]);
      pixels[i] = maxval == 255 ? static_cast<std::uint8_t>(v > 255 ? 255 : v) : scale(v);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      long long v = 0;
      if (!pgm_token(data, size, pos, v)) {
        error = "P2 raster truncated or malformed at pixel " + std::to_string(i);
        return false;
      }
      pixels[i] = scale(v);
    }
  }
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.pixels = std::move(pixels);
  return true;
}

bool decode_bmp(const std::uint8_t* data, std::size_t size, GrayImage& out, std::string& error) {
  if (size < 14 + 40 || data[0] != 'B' || data[1] != 'M') {
    error = "not a BMP or header truncated";
    return false;
  }
  const std::uint32_t pixel_offset = le32(data + 10);
  const std::uint32_t header_size = le32(data + 14);
  if (header_size < 40 || 14 + static_cast<std::size_t>(header_size) > size) {
    error = "unsupported BMP header size " + std::to_string(header_size) + " (need BITMAPINFOHEADER or later)";
    return false;
  }
  const auto w = static_cast<std::int32_t>(le32(data + 18));
  const auto h_signed = static_cast<std::int32_t>(le32(data + 22));
  const std::uint16_t planes = le16(data + 26);
  const std::uint16_t bpp = le16(data + 28);
  const std::uint32_t compression = le32(data + 30);
  std::uint32_t colors_used = le32(data + 46);
  const bool top_down = h_signed < 0;
  const long long h = top_down ? -static_cast<long long>(h_signed) : h_signed;
  if (!dims_ok(w, h, error)) return false;
  if (planes != 1) {
    error = "BMP planes " + std::to_string(planes) + " != 1";
    return false;
  }
  if (bpp != 8 && bpp != 24 && bpp != 32) {
    error = "unsupported BMP bit depth " + std::to_string(bpp) + " (supported 8, 24, 32)";
    return false;
  }
  // BI_RGB, or BI_BITFIELDS with the standard 32-bit BGRX masks (what most writers emit).
  if (compression == 3 && bpp == 32) {
    const std::size_t mask_at = 14 + 40;  // right after the 40-byte core header in every variant
    if (mask_at + 12 > size) {
      error = "BMP bitfield masks truncated";
      return false;
    }
    if (le32(data + mask_at) != 0x00FF0000u || le32(data + mask_at + 4) != 0x0000FF00u ||
        le32(data + mask_at + 8) != 0x000000FFu) {
      error = "unsupported BMP bitfield masks";
      return false;
    }
  } else if (compression != 0) {
    error = "unsupported BMP compression " + std::to_string(compression) + " (only uncompressed)";
    return false;
  }
  std::uint8_t palette_luma[256] = {0};
  if (bpp == 8) {
    if (colors_used == 0) colors_used = 256;
    if (colors_used > 256) {
      error = "BMP palette size " + std::to_string(colors_used) + " > 256";
      return false;
    }
    const std::size_t pal_at = 14 + header_size;
    if (pal_at + 4 * static_cast<std::size_t>(colors_used) > size) {
      error = "BMP palette truncated";
      return false;
    }
    for (std::uint32_t i = 0; i < colors_used; ++i) {
      const std::uint8_t* e = data + pal_at + 4 * i;  // B, G, R, reserved
      palette_luma[i] = luma(e[2], e[1], e[0]);
    }
  }
  const std::size_t bytes_pp = bpp / 8;
  const std::size_t row_bytes = (static_cast<std::size_t>(w) * bytes_pp + 3) & ~std::size_t{3};
  const std::size_t needed = row_bytes * static_cast<std::size_t>(h);
  if (pixel_offset > size || size - pixel_offset < needed) {
    error = "BMP pixel data truncated (" + std::to_string(pixel_offset > size ? 0 : size - pixel_offset) +
            " of " + std::to_string(needed) + " bytes)";
    return false;
  }
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (long long y = 0; y < h; ++y) {
    const long long src_row = top_down ? y : h - 1 - y;
    const std::uint8_t* row = data + pixel_offset + static_cast<std::size_t>(src_row) * row_bytes;
    std::uint8_t* dst = pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (std::int32_t x = 0; x < w; ++x) {
      if (bpp == 8) {
        dst[x] = palette_luma[row[x]];  // indices >= colors_used read 0 (black), never out of bounds
      } else {
        const std::uint8_t* p = row + static_cast<std::size_t>(x) * bytes_pp;
        dst[x] = luma(p[2], p[1], p[0]);
      }
    }
  }
  out.width = w;
  out.height = static_cast<int>(h);
  out.pixels = std::move(pixels);
  return true;
}

bool decode_png(const std::uint8_t* data, std::size_t size, GrayImage& out, std::string& error) {
  if (size < 8 || png_sig_cmp(data, 0, 8) != 0) {
    error = "not a PNG";
    return false;
  }
  PngError err;
  MemReader reader{data, size, 0};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_read_struct(&png, &info, nullptr);
    error = "libpng initialisation failed";
    return false;
  }
  // Buffers live in this frame, so longjmp back here skips no destructor.
  std::vector<std::uint8_t> pixels;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    error = std::string("PNG: ") + err.message;
    return false;
  }
  png_set_read_fn(png, &reader, png_mem_read);
  png_set_user_limits(png, kMaxImageDimension, kMaxImageDimension);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info);
  const png_uint_32 h = png_get_image_height(png, info);
  const int color = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (depth == 16) png_set_scale_16(png);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if ((color & PNG_COLOR_MASK_ALPHA) != 0) png_set_strip_alpha(png);
  png_set_strip_alpha(png);  // also drops tRNS-derived alpha after palette expansion
  if (color == PNG_COLOR_TYPE_PALETTE || (color & PNG_COLOR_MASK_COLOR) != 0) {
    png_set_rgb_to_gray_fixed(png, 1, -1, -1);  // default (BT.709-ish) weights
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_channels(png, info) != 1 || png_get_rowbytes(png, info) != w) {
    png_destroy_read_struct(&png, &info, nullptr);
    error = "PNG: unexpected layout after conversion to 8-bit gray";
    return false;
  }
  pixels.resize(static_cast<std::size_t>(w) * h);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = pixels.data() + static_cast<std::size_t>(y) * w;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.pixels = std::move(pixels);
  return true;
}

bool read_image(const std::string& path, GrayImage& out, std::string& error) {
  std::vector<std::uint8_t> bytes;
  if (!read_file(path, bytes, error)) return false;
  bool ok = false;
  if (bytes.size() >= 8 && png_sig_cmp(bytes.data(), 0, 8) == 0) {
    ok = decode_png(bytes.data(), bytes.size(), out, error);
  } else if (bytes.size() >= 2 && bytes[0] == 'B' && bytes[1] == 'M') {
    ok = decode_bmp(bytes.data(), bytes.size(), out, error);
  } else if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '2' || bytes[1] == '5')) {
    ok = decode_pgm(bytes.data(), bytes.size(), out, error);
  } else {
    error = "unknown image format (expected PGM P2/P5, BMP or PNG)";
  }
  if (!ok) error = path + ": " + error;
  return ok;
}

bool write_pgm(const std::string& path, const GrayImage& img, std::string& error) {
  if (!dims_ok(img.width, img.height, error)) {
    error = path + ": " + error;
    return false;
  }
  const std::size_t n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
  if (img.pixels.size() != n) {
    error = path + ": pixel buffer size " + std::to_string(img.pixels.size()) + " != width*height";
    return false;
  }
  std::ofstream f(path, std::ios::binary);
  if (!f) {
    error = path + ": cannot open for writing";
    return false;
  }
  f << "P5\n" << img.width << ' ' << img.height << "\n255\n";
  f.write(reinterpret_cast<const char*>(img.pixels.data()), static_cast<std::streamsize>(n));
  if (!f) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

bool write_png(const std::string& path, const GrayImage& img, std::string& error) {
  return write_png_rows(path, img.width, img.height, 1, img.pixels, error);
}

bool write_png_rgb(const std::string& path, const RgbImage& img, std::string& error) {
  return write_png_rows(path, img.width, img.height, 3, img.pixels, error);
}

}  // namespace edgeflight::dataset
