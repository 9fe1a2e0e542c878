#pragma once
// Image file IO for datasets, textures and tools. Everything is converted to 8-bit gray.
// Errors are returned (false + message naming the file and the problem), never thrown, so the
// per-frame readers can count and skip a corrupted file.
#include <cstdint>
#include <string>
#include <vector>

namespace edgeflight::dataset {

struct GrayImage {  // row-major, stride == width
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};

// 8-bit gray from PGM (P2/P5, 8/16-bit), BMP (8-bit palette, 24/32-bit, uncompressed, bottom-up or top-down),
// PNG (libpng; gray/RGB/RGBA/palette, 8/16-bit -> luma). Returns false and fills `error` on failure.
bool read_image(const std::string& path, GrayImage& out, std::string& error);
bool write_pgm(const std::string& path, const GrayImage& img, std::string& error);
bool write_png(const std::string& path, const GrayImage& img, std::string& error);

// Colour image for plots: row-major, 3 bytes (R, G, B) per pixel, stride == 3 * width.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};
bool write_png_rgb(const std::string& path, const RgbImage& img, std::string& error);

// Decoders on an in-memory file (what read_image uses after sniffing the magic bytes); exposed so tests
// and network code can feed buffers without touching the file system.
bool decode_pgm(const std::uint8_t* data, std::size_t size, GrayImage& out, std::string& error);
bool decode_bmp(const std::uint8_t* data, std::size_t size, GrayImage& out, std::string& error);
bool decode_png(const std::uint8_t* data, std::size_t size, GrayImage& out, std::string& error);

// Largest accepted dimension; protects against absurd allocations from garbage headers.
inline constexpr int kMaxImageDimension = 16384;

}  // namespace edgeflight::dataset
