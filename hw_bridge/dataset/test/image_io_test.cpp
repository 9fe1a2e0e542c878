#include "edgeflight/dataset/image_io.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "edgeflight/testsupport/require_dataset.hpp"

namespace fs = std::filesystem;
using edgeflight::dataset::GrayImage;
using edgeflight::dataset::read_image;
using edgeflight::dataset::RgbImage;

namespace {

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("ef_image_io_test_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

GrayImage pattern(int w, int h) {
  GrayImage img;
  img.width = w;
  img.height = h;
  img.pixels.resize(static_cast<std::size_t>(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.pixels[static_cast<std::size_t>(y * w + x)] = static_cast<std::uint8_t>((x * 7 + y * 13) & 0xFF);
  return img;
}

void put16(std::vector<std::uint8_t>& b, std::size_t at, unsigned v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}

// Independent minimal BMP writer (the library only reads BMP): gray values written as B=G=R so the
// expected luma is the value itself.
std::vector<std::uint8_t> make_bmp(const GrayImage& img, int bpp, bool top_down, bool bitfields = false) {
  const int bytes_pp = bpp / 8;
  const std::size_t row = (static_cast<std::size_t>(img.width * bytes_pp) + 3) & ~std::size_t{3};
  const std::size_t palette = bpp == 8 ? 1024 : 0;
  const std::size_t masks = bitfields ? 12 : 0;
  const std::size_t offset = 14 + 40 + masks + palette;
  std::vector<std::uint8_t> b(offset + row * static_cast<std::size_t>(img.height), 0);
  b[0] = 'B';
  b[1] = 'M';
  put32(b, 2, static_cast<std::uint32_t>(b.size()));
  put32(b, 10, static_cast<std::uint32_t>(offset));
  put32(b, 14, 40);
  put32(b, 18, static_cast<std::uint32_t>(img.width));
  put32(b, 22, static_cast<std::uint32_t>(top_down ? -img.height : img.height));
  put16(b, 26, 1);
  put16(b, 28, static_cast<unsigned>(bpp));
  put32(b, 30, bitfields ? 3 : 0);
  if (bitfields) {
    put32(b, 54, 0x00FF0000u);
    put32(b, 58, 0x0000FF00u);
    put32(b, 62, 0x000000FFu);
  }
  if (bpp == 8) {
    for (int i = 0; i < 256; ++i) {
      // Reversed gray palette: index i shows 255 - i, so the test sees palette lookup really happens.
      const auto v = static_cast<std::uint8_t>(255 - i);
      b[14 + 40 + 4 * static_cast<std::size_t>(i)] = v;
      b[14 + 40 + 4 * static_cast<std::size_t>(i) + 1] = v;
      b[14 + 40 + 4 * static_cast<std::size_t>(i) + 2] = v;
    }
  }
  for (int y = 0; y < img.height; ++y) {
    const int file_row = top_down ? y : img.height - 1 - y;
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t v = img.pixels[static_cast<std::size_t>(y * img.width + x)];
      std::uint8_t* p = b.data() + offset + static_cast<std::size_t>(file_row) * row + static_cast<std::size_t>(x * bytes_pp);
      if (bpp == 8) {
        p[0] = static_cast<std::uint8_t>(255 - v);
      } else {
        p[0] = p[1] = p[2] = v;
        if (bpp == 32) p[3] = 0xAB;
      }
    }
  }
  return b;
}

std::string write_bytes(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const std::string path = (temp_dir() / name).string();
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// 16-bit gray PNG via libpng directly (the library writes only 8-bit).
void write_png16(const std::string& path, int w, int h, const std::vector<std::uint16_t>& v) {
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  ASSERT_NE(fp, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 16, PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  std::vector<std::uint8_t> row(static_cast<std::size_t>(2 * w));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint16_t s = v[static_cast<std::size_t>(y * w + x)];
      row[static_cast<std::size_t>(2 * x)] = static_cast<std::uint8_t>(s >> 8);
      row[static_cast<std::size_t>(2 * x + 1)] = static_cast<std::uint8_t>(s & 0xFF);
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(fp);
}

}  // namespace

TEST(ImageIo, PgmRoundTrip) {
  const GrayImage img = pattern(37, 21);
  std::string err;
  const std::string path = (temp_dir() / "rt.pgm").string();
  ASSERT_TRUE(edgeflight::dataset::write_pgm(path, img, err)) << err;
  GrayImage back;
  ASSERT_TRUE(read_image(path, back, err)) << err;
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 21);
  EXPECT_EQ(back.pixels, img.pixels);
}

TEST(ImageIo, PngRoundTrip) {
  const GrayImage img = pattern(64, 33);
  std::string err;
  const std::string path = (temp_dir() / "rt.png").string();
  ASSERT_TRUE(edgeflight::dataset::write_png(path, img, err)) << err;
  GrayImage back;
  ASSERT_TRUE(read_image(path, back, err)) << err;
  EXPECT_EQ(back.width, 64);
  EXPECT_EQ(back.height, 33);
  EXPECT_EQ(back.pixels, img.pixels);
}

TEST(ImageIo, RgbPngReadsAsLuma) {
  RgbImage rgb;
  rgb.width = 3;
  rgb.height = 1;
  rgb.pixels = {255, 0, 0, 0, 255, 0, 90, 90, 90};
  std::string err;
  const std::string path = (temp_dir() / "rgb.png").string();
  ASSERT_TRUE(edgeflight::dataset::write_png_rgb(path, rgb, err)) << err;
  GrayImage g;
  ASSERT_TRUE(read_image(path, g, err)) << err;
  ASSERT_EQ(g.pixels.size(), 3u);
  EXPECT_NEAR(g.pixels[0], 54, 2);   // 0.2126 * 255
  EXPECT_NEAR(g.pixels[1], 182, 2);  // 0.7152 * 255
  EXPECT_NEAR(g.pixels[2], 90, 1);   // gray stays gray
}

TEST(ImageIo, Png16BitScalesTo8) {
  const std::string path = (temp_dir() / "g16.png").string();
  write_png16(path, 2, 2, {0, 65535, 32896, 257 * 17});
  GrayImage g;
  std::string err;
  ASSERT_TRUE(read_image(path, g, err)) << err;
  EXPECT_EQ(g.pixels, (std::vector<std::uint8_t>{0, 255, 128, 17}));
}

TEST(ImageIo, Pgm16BitAndAsciiWithComments) {
  std::string err;
  GrayImage g;
  const std::string ascii = "P2\n# comment line\n3 1 # trailing\n1000\n0 500 1000\n";
  ASSERT_TRUE(read_image(write_bytes("a.pgm", {ascii.begin(), ascii.end()}), g, err)) << err;
  EXPECT_EQ(g.pixels, (std::vector<std::uint8_t>{0, 128, 255}));
  std::vector<std::uint8_t> bin = {'P', '5', '\n', '2', ' ', '1', '\n', '6', '5', '5', '3', '5', '\n', 0xFF, 0xFF, 0x00, 0x00};
  ASSERT_TRUE(read_image(write_bytes("b.pgm", bin), g, err)) << err;
  EXPECT_EQ(g.pixels, (std::vector<std::uint8_t>{255, 0}));
}

class BmpVariant : public ::testing::TestWithParam<std::tuple<int, bool, bool>> {};

TEST_P(BmpVariant, ReadsExactly) {
  const auto [bpp, top_down, bitfields] = GetParam();
  const GrayImage img = pattern(13, 7);  // odd width exercises row padding
  std::string name = "v";
  name += std::to_string(bpp);
  name += top_down ? "t" : "b";
  name += bitfields ? "f.bmp" : ".bmp";
  const std::string path = write_bytes(name, make_bmp(img, bpp, top_down, bitfields));
  GrayImage back;
  std::string err;
  ASSERT_TRUE(read_image(path, back, err)) << err;
  EXPECT_EQ(back.width, 13);
  EXPECT_EQ(back.height, 7);
  EXPECT_EQ(back.pixels, img.pixels);
}

INSTANTIATE_TEST_SUITE_P(All, BmpVariant,
                         ::testing::Values(std::make_tuple(8, false, false), std::make_tuple(8, true, false),
                                           std::make_tuple(24, false, false), std::make_tuple(24, true, false),
                                           std::make_tuple(32, false, false), std::make_tuple(32, true, true)));

TEST(ImageIo, TruncatedFilesFailCleanly) {
  const GrayImage img = pattern(20, 10);
  std::string err;
  const std::string png_path = (temp_dir() / "full.png").string();
  const std::string pgm_path = (temp_dir() / "full.pgm").string();
  ASSERT_TRUE(edgeflight::dataset::write_png(png_path, img, err));
  ASSERT_TRUE(edgeflight::dataset::write_pgm(pgm_path, img, err));
  const std::vector<std::vector<std::uint8_t>> full = {file_bytes(png_path), file_bytes(pgm_path), make_bmp(img, 8, false),
                                                       make_bmp(img, 24, true)};
  for (std::size_t f = 0; f < full.size(); ++f) {
    for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{20}, std::size_t{60}, full[f].size() / 2,
                            full[f].size() - 1}) {
      if (cut >= full[f].size()) continue;
      std::vector<std::uint8_t> part(full[f].begin(), full[f].begin() + static_cast<std::ptrdiff_t>(cut));
      GrayImage out;
      err.clear();
      EXPECT_FALSE(read_image(write_bytes("cut.bin", part), out, err)) << "file " << f << " cut " << cut;
      EXPECT_FALSE(err.empty());
    }
  }
}

TEST(ImageIo, GarbageNeverCrashes) {
  std::mt19937 rng(42);
  const GrayImage img = pattern(16, 8);
  std::string err;
  const std::string png_path = (temp_dir() / "g.png").string();
  ASSERT_TRUE(edgeflight::dataset::write_png(png_path, img, err));
  const std::vector<std::vector<std::uint8_t>> seeds = {file_bytes(png_path), make_bmp(img, 8, false), make_bmp(img, 32, false)};
  for (int iter = 0; iter < 300; ++iter) {
    std::vector<std::uint8_t> b = seeds[static_cast<std::size_t>(iter) % seeds.size()];
    for (int k = 0; k < 8; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    GrayImage out;
    err.clear();
    if (read_image(write_bytes("garbage.bin", b), out, err)) {
      EXPECT_EQ(out.pixels.size(), static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height));
    } else {
      EXPECT_FALSE(err.empty());
    }
  }
  GrayImage out;
  EXPECT_FALSE(read_image(write_bytes("txt.bin", {'h', 'e', 'l', 'l', 'o'}), out, err));
  EXPECT_NE(err.find("unknown image format"), std::string::npos) << err;
  EXPECT_FALSE(read_image((temp_dir() / "does_not_exist.png").string(), out, err));
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
}

TEST(ImageIo, HugeDimensionsRejected) {
  GrayImage img = pattern(4, 4);
  std::vector<std::uint8_t> b = make_bmp(img, 8, false);
  put32(b, 18, 1u << 30);
  GrayImage out;
  std::string err;
  EXPECT_FALSE(read_image(write_bytes("huge.bmp", b), out, err));
  EXPECT_NE(err.find("dimensions"), std::string::npos) << err;
}

TEST(ImageIo, WriteRejectsInconsistentBuffer) {
  GrayImage img = pattern(4, 4);
  img.pixels.pop_back();
  std::string err;
  EXPECT_FALSE(edgeflight::dataset::write_png((temp_dir() / "x.png").string(), img, err));
  EXPECT_FALSE(edgeflight::dataset::write_pgm((temp_dir() / "x.pgm").string(), img, err));
}

TEST(ImageIo, RealPhotoPng) {
  GrayImage g;
  std::string err;
  const std::string path = "/usr/lib/python3/dist-packages/skimage/data/gravel.png";
  if (!fs::exists(path)) GTEST_SKIP() << "skimage data not installed";
  ASSERT_TRUE(read_image(path, g, err)) << err;
  EXPECT_EQ(g.width, 512);
  EXPECT_EQ(g.height, 512);
}

TEST(ImageIo, RealDatasetBmpsAre256x96) {
  EF_REQUIRE_DATASET("");
  const fs::path root = edgeflight::testsupport::dataset_dir();
  for (const char* take : {"take1", "take3", "take4"}) {
    for (int n : {1, 2, 100}) {
      GrayImage g;
      std::string err;
      ASSERT_TRUE(read_image((root / take / (std::to_string(n) + ".bmp")).string(), g, err)) << err;
      EXPECT_EQ(g.width, 256);
      EXPECT_EQ(g.height, 96);
      // Real camera images: not constant.
      const auto [mn, mx] = std::minmax_element(g.pixels.begin(), g.pixels.end());
      EXPECT_GT(*mx - *mn, 20);
    }
  }
}
