// Conversion, stereo split and exact area averaging on synthetic buffers; device errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "edgeflight/v4l2/camera.hpp"
#include "edgeflight/v4l2/convert.hpp"

namespace edgeflight::v4l2 {
namespace {

std::vector<std::uint8_t> pattern(int w, int h, unsigned seed) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(w * h));
  unsigned x = seed;
  for (auto& p : img) {
    x = x * 1103515245u + 12345u;
    p = static_cast<std::uint8_t>(x >> 23);
  }
  return img;
}

// Reference: every output pixel integrates the source over its footprint, by brute force in
// double with the exact interval overlaps.
double reference_area(const std::vector<std::uint8_t>& src, int sw, int sh, int dw, int dh, int ox, int oy) {
  const double x0 = static_cast<double>(ox) * sw / dw, x1 = static_cast<double>(ox + 1) * sw / dw;
  const double y0 = static_cast<double>(oy) * sh / dh, y1 = static_cast<double>(oy + 1) * sh / dh;
  double sum = 0.0;
  for (int y = static_cast<int>(std::floor(y0)); y < std::min(sh, static_cast<int>(std::ceil(y1))); ++y) {
    const double wy = std::min(y1, y + 1.0) - std::max(y0, static_cast<double>(y));
    for (int x = static_cast<int>(std::floor(x0)); x < std::min(sw, static_cast<int>(std::ceil(x1))); ++x) {
      const double wx = std::min(x1, x + 1.0) - std::max(x0, static_cast<double>(x));
      sum += wx * wy * src[static_cast<std::size_t>(y * sw + x)];
    }
  }
  return sum / ((x1 - x0) * (y1 - y0));
}

TEST(ToGray, GreyWithPaddedStride) {
  const int w = 5, h = 3, stride = 8;
  std::vector<std::uint8_t> src(static_cast<std::size_t>(stride * h), 0xEE);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) src[static_cast<std::size_t>(y * stride + x)] = static_cast<std::uint8_t>(10 * y + x);
  std::vector<std::uint8_t> dst(static_cast<std::size_t>(w * h));
  ASSERT_EQ(to_gray(PixelFormat::kGrey, src.data(), src.size(), w, h, stride, dst.data(), w), ConvertStatus::kOk);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) EXPECT_EQ(dst[static_cast<std::size_t>(y * w + x)], 10 * y + x);
  // The last row may end right after its pixels (no trailing padding).
  EXPECT_EQ(to_gray(PixelFormat::kGrey, src.data(), static_cast<std::size_t>(2 * stride + w), w, h, stride, dst.data(), w),
            ConvertStatus::kOk);
  EXPECT_EQ(to_gray(PixelFormat::kGrey, src.data(), static_cast<std::size_t>(2 * stride + w - 1), w, h, stride, dst.data(), w),
            ConvertStatus::kShortBuffer);
}

TEST(ToGray, YuyvTakesLuma) {
  const int w = 4, h = 2;
  std::vector<std::uint8_t> src(static_cast<std::size_t>(2 * w * h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; x += 2) {
      std::uint8_t* p = src.data() + 2 * (y * w + x);
      p[0] = static_cast<std::uint8_t>(100 + 10 * y + x);  // Y0
      p[1] = 17;                                           // U
      p[2] = static_cast<std::uint8_t>(101 + 10 * y + x);  // Y1
      p[3] = 211;                                          // V
    }
  }
  std::vector<std::uint8_t> dst(static_cast<std::size_t>(w * h));
  ASSERT_EQ(to_gray(PixelFormat::kYuyv, src.data(), src.size(), w, h, 0, dst.data(), w), ConvertStatus::kOk);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) EXPECT_EQ(dst[static_cast<std::size_t>(y * w + x)], 100 + 10 * y + x);
}

TEST(ToGray, RejectsBadInput) {
  std::vector<std::uint8_t> buf(64), dst(64);
  EXPECT_EQ(to_gray(PixelFormat::kGrey, nullptr, 64, 4, 4, 0, dst.data(), 4), ConvertStatus::kNullBuffer);
  EXPECT_EQ(to_gray(PixelFormat::kGrey, buf.data(), 64, 4, 4, 0, nullptr, 4), ConvertStatus::kNullBuffer);
  EXPECT_EQ(to_gray(PixelFormat::kYuyv, buf.data(), 64, 3, 4, 0, dst.data(), 4), ConvertStatus::kBadDimensions);
  EXPECT_EQ(to_gray(PixelFormat::kYuyv, buf.data(), 64, 4, 4, 6, dst.data(), 4), ConvertStatus::kBadDimensions);
  EXPECT_EQ(to_gray(PixelFormat::kGrey, buf.data(), 64, 0, 4, 0, dst.data(), 4), ConvertStatus::kBadDimensions);
  EXPECT_EQ(to_gray(PixelFormat::kYuyv, buf.data(), 31, 4, 4, 0, dst.data(), 4), ConvertStatus::kShortBuffer);
}

TEST(AreaScaler, IntegerRatioIsBlockMean) {
  const int sw = 640, sh = 480, dw = 128, dh = 96;
  const auto src = pattern(sw, sh, 3);
  AreaScaler scaler(sw, sh, dw, dh);
  std::vector<std::uint8_t> dst(static_cast<std::size_t>(dw * dh));
  ASSERT_EQ(scaler.scale(src.data(), sw, dst.data(), dw), ConvertStatus::kOk);
  for (int y = 0; y < dh; ++y) {
    for (int x = 0; x < dw; ++x) {
      int sum = 0;
      for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 5; ++i) sum += src[static_cast<std::size_t>((5 * y + j) * sw + 5 * x + i)];
      EXPECT_EQ(dst[static_cast<std::size_t>(y * dw + x)], static_cast<int>(std::floor(sum / 25.0 + 0.5))) << x << "," << y;
    }
  }
}

TEST(AreaScaler, NonIntegerRatioIsExactAreaMean) {
  for (const auto& [sw, sh, dw, dh] : {std::tuple{300, 200, 128, 96}, std::tuple{7, 5, 3, 2}, std::tuple{352, 288, 128, 96},
                                       std::tuple{100, 80, 128, 96}}) {
    const auto src = pattern(sw, sh, static_cast<unsigned>(sw + sh));
    AreaScaler scaler(sw, sh, dw, dh);
    std::vector<std::uint8_t> dst(static_cast<std::size_t>(dw * dh));
    ASSERT_EQ(scaler.scale(src.data(), sw, dst.data(), dw), ConvertStatus::kOk);
    for (int y = 0; y < dh; ++y) {
      for (int x = 0; x < dw; ++x) {
        const double ref = reference_area(src, sw, sh, dw, dh, x, y);
        // Rounded to the nearest integer; float accumulation may tip an exact .5.
        EXPECT_LE(std::fabs(dst[static_cast<std::size_t>(y * dw + x)] - ref), 0.5 + 1e-3) << sw << "x" << sh << " at " << x << "," << y;
      }
    }
  }
  // Three columns into two: the middle one is shared half and half.
  const std::uint8_t row[3] = {30, 90, 150};
  AreaScaler three_to_two(3, 1, 2, 1);
  std::uint8_t out[2];
  ASSERT_EQ(three_to_two.scale(row, 3, out, 2), ConvertStatus::kOk);
  EXPECT_EQ(out[0], 50);   // (30 + 0.5 * 90) / 1.5
  EXPECT_EQ(out[1], 130);  // (0.5 * 90 + 150) / 1.5
}

TEST(AreaScaler, ConstantStaysConstantAndBadArgs) {
  std::vector<std::uint8_t> src(333 * 217, 201);
  AreaScaler s(333, 217, 128, 96);
  std::vector<std::uint8_t> dst(128 * 96);
  ASSERT_EQ(s.scale(src.data(), 333, dst.data(), 128), ConvertStatus::kOk);
  for (auto p : dst) EXPECT_EQ(p, 201);
  EXPECT_EQ(s.scale(nullptr, 333, dst.data(), 128), ConvertStatus::kNullBuffer);
  EXPECT_EQ(s.scale(src.data(), 300, dst.data(), 128), ConvertStatus::kBadDimensions);
  EXPECT_THROW(AreaScaler(0, 10, 5, 5), std::invalid_argument);
}

TEST(FrameConverter, SideBySideStereoSplitsAndScales) {
  // YUYV 512x192 frame: left half luma 40, right half luma 220; output 128x96 per camera.
  FrameConverterConfig c;
  c.input_width_px = 512;
  c.input_height_px = 192;
  c.format = PixelFormat::kYuyv;
  c.layout = StereoLayout::kSideBySide;
  std::vector<std::uint8_t> frame(2 * 512 * 192, 128);  // chroma bytes stay 128
  for (int y = 0; y < 192; ++y)
    for (int x = 0; x < 512; ++x) frame[static_cast<std::size_t>(2 * (y * 512 + x))] = static_cast<std::uint8_t>(x < 256 ? 40 : 220);
  std::vector<std::uint8_t> left(128 * 96), right(128 * 96);
  FrameConverter conv(c);
  ASSERT_EQ(conv.convert(frame.data(), frame.size(), 0, left.data(), right.data()), ConvertStatus::kOk);
  EXPECT_EQ(left.front(), 40);
  EXPECT_EQ(left.back(), 40);
  EXPECT_EQ(right.front(), 220);
  EXPECT_EQ(right.back(), 220);
  c.left_camera_is_right_half = true;  // stereo-board layout
  FrameConverter swapped(c);
  ASSERT_EQ(swapped.convert(frame.data(), frame.size(), 0, left.data(), right.data()), ConvertStatus::kOk);
  EXPECT_EQ(left[5000], 220);
  EXPECT_EQ(right[5000], 40);
  EXPECT_EQ(conv.convert(frame.data(), frame.size() - 1, 0, left.data(), right.data()), ConvertStatus::kShortBuffer);
  EXPECT_EQ(conv.convert(frame.data(), frame.size(), 0, left.data(), nullptr), ConvertStatus::kNullBuffer);
}

TEST(FrameConverter, MonoGreyDownscale) {
  FrameConverterConfig c;
  c.input_width_px = 256;
  c.input_height_px = 192;
  c.format = PixelFormat::kGrey;
  std::vector<std::uint8_t> frame(256 * 192);
  for (int y = 0; y < 192; ++y)
    for (int x = 0; x < 256; ++x) frame[static_cast<std::size_t>(y * 256 + x)] = static_cast<std::uint8_t>(x % 2 == 0 ? 10 : 30);
  std::vector<std::uint8_t> out(128 * 96);
  FrameConverter conv(c);
  ASSERT_EQ(conv.convert(frame.data(), frame.size(), 256, out.data(), nullptr), ConvertStatus::kOk);
  for (auto p : out) EXPECT_EQ(p, 20);
}

TEST(FrameConverter, ConfigValidation) {
  FrameConverterConfig c;
  c.input_width_px = 641;
  c.format = PixelFormat::kYuyv;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("input_width_px: value 641 not allowed: an even width for YUYV"), std::string::npos) << e.what();
  }
  c = {};
  c.output_height_px = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.output_width_px = 1000;
  EXPECT_THROW(FrameConverter{c}, std::invalid_argument);
}

TEST(V4l2Camera, MissingDeviceIsAClearError) {
  V4l2Camera cam;
  V4l2Config c;
  c.device = "/dev/video-does-not-exist";
  const V4l2Status s = cam.open(c);
  EXPECT_EQ(s.code, V4l2Error::kNoDevice);
  EXPECT_NE(s.message.find("/dev/video-does-not-exist"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("does not exist"), std::string::npos) << s.message;
  EXPECT_FALSE(cam.is_open());
  CapturedFrame f;
  EXPECT_EQ(cam.wait_frame(10, f).code, V4l2Error::kNotOpen);
}

TEST(V4l2Camera, NonVideoFilesAreRejected) {
  V4l2Camera cam;
  V4l2Config c;
  c.device = "/dev/null";  // a character device, but not V4L2
  V4l2Status s = cam.open(c);
  EXPECT_EQ(s.code, V4l2Error::kNotV4l2) << s.message;
  EXPECT_FALSE(cam.is_open());
  const std::string path = std::string(::testing::TempDir()) + "ef_v4l2_regular_file";
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
  c.device = path;
  s = cam.open(c);
  EXPECT_EQ(s.code, V4l2Error::kNotV4l2) << s.message;
  std::remove(path.c_str());
  c.device = "/dev/video0";
  c.buffer_count = 1;
  EXPECT_EQ(cam.open(c).code, V4l2Error::kInvalidConfig);
}

}  // namespace
}  // namespace edgeflight::v4l2
