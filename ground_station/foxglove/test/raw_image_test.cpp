// StereoFrame -> foxglove::RawImage: payloads encoded by introspection's independent CDR encoder
// are read in place, and RawImage payloads decode with introspection's decoder from the schema text.
#include <gtest/gtest.h>

#include "edgeflight/foxglove/raw_image.hpp"
#include "edgeflight/introspection/cdr.hpp"

namespace fx = edgeflight::foxglove;
namespace intro = edgeflight::introspection;
using V = intro::Value;

namespace {

std::vector<std::uint8_t> pattern(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed + i * 7);
  return v;
}

std::vector<std::uint8_t> stereo_payload(std::uint16_t w, std::uint16_t h, const std::string& source,
                                         std::size_t left_n, std::size_t right_n,
                                         intro::Endian endian = intro::Endian::kLittle) {
  V f = V::make_struct();
  f.add("stamp_ns", V::make_uint(1'765'000'123'456'789ull));
  f.add("seq", V::make_uint(42));
  f.add("width_px", V::make_uint(w));
  f.add("height_px", V::make_uint(h));
  f.add("exposure_s", V::make_float(0.004));
  f.add("source", V::make_string(source));
  f.add("left", V::make_bytes(pattern(left_n, 1)));
  f.add("right", V::make_bytes(pattern(right_n, 99)));
  std::vector<std::uint8_t> out;
  std::string error;
  EXPECT_TRUE(intro::encode_cdr(intro::builtin_registry(), std::string(fx::kStereoFrameSchemaName), f, out, error, endian))
      << error;
  return out;
}

}  // namespace

TEST(RawImage, StereoFrameIsReadInPlaceForEitherByteOrder) {
  for (auto endian : {intro::Endian::kLittle, intro::Endian::kBig}) {
    // "stereo" + NUL ends the string at body offset 31: the image length needs 1 byte of padding.
    const auto payload = stereo_payload(5, 3, "stereo", 15, 15, endian);
    fx::StereoFrameView f;
    const char* error = "";
    ASSERT_TRUE(fx::parse_stereo_frame(payload, f, error)) << error;
    EXPECT_EQ(f.stamp_ns, 1'765'000'123'456'789ull);
    EXPECT_EQ(f.seq, 42u);
    EXPECT_EQ(f.width_px, 5);
    EXPECT_EQ(f.height_px, 3);
    EXPECT_EQ(std::vector<std::uint8_t>(f.left.begin(), f.left.end()), pattern(15, 1));
    EXPECT_EQ(std::vector<std::uint8_t>(f.right.begin(), f.right.end()), pattern(15, 99));
  }
}

TEST(RawImage, MalformedFramesAreRefusedWithAReason) {
  fx::StereoFrameView f;
  const char* error = nullptr;
  EXPECT_FALSE(fx::parse_stereo_frame(stereo_payload(5, 3, "sim", 14, 15), f, error));
  EXPECT_STREQ(error, "StereoFrame image size is not width_px * height_px");
  EXPECT_FALSE(fx::parse_stereo_frame(stereo_payload(5, 3, "sim", 15, 16), f, error));
  const auto good = stereo_payload(5, 3, "sim", 15, 15);
  for (std::size_t cut = 0; cut < good.size(); ++cut) {
    error = nullptr;
    EXPECT_FALSE(fx::parse_stereo_frame(std::span(good.data(), cut), f, error)) << cut;
    EXPECT_NE(error, nullptr);
  }
  auto bad_header = good;
  bad_header[0] = 7;
  EXPECT_FALSE(fx::parse_stereo_frame(bad_header, f, error));
}

TEST(RawImage, EncodesAMono8ImageThatTheSchemaDecodes) {
  intro::TypeRegistry registry;
  registry.add_idl("RawImage", fx::raw_image_schema_idl());
  ASSERT_NE(registry.find_struct(fx::kRawImageSchemaName), nullptr);
  const auto pixels = pattern(6 * 4, 3);
  std::vector<std::uint8_t> out;
  const char* error = nullptr;
  ASSERT_TRUE(fx::encode_raw_image_mono8(12'000'000'005ull, "stereo_left", 6, 4, pixels, out, error)) << error;
  const auto d = intro::decode_cdr(registry, fx::kRawImageSchemaName, out);
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_EQ(d.consumed, out.size());
  EXPECT_EQ(d.value.find("timestamp.sec")->u, 12u);
  EXPECT_EQ(d.value.find("timestamp.nsec")->u, 5u);
  EXPECT_EQ(d.value.find("frame_id")->s, "stereo_left");
  EXPECT_EQ(d.value.find("width")->u, 6u);
  EXPECT_EQ(d.value.find("height")->u, 4u);
  EXPECT_EQ(d.value.find("encoding")->s, "mono8");
  EXPECT_EQ(d.value.find("step")->u, 6u);
  EXPECT_EQ(d.value.find("data")->bytes, pixels);

  // The buffer is reused: a second image of the same size does not reallocate.
  const auto* before = out.data();
  ASSERT_TRUE(fx::encode_raw_image_mono8(13'000'000'000ull, "stereo_left", 6, 4, pixels, out, error));
  EXPECT_EQ(out.data(), before);

  EXPECT_FALSE(fx::encode_raw_image_mono8(1, "x", 6, 4, std::span(pixels.data(), 23), out, error));
  EXPECT_FALSE(fx::encode_raw_image_mono8((1ull << 32) * 1'000'000'000ull, "x", 6, 4, pixels, out, error));
  EXPECT_STREQ(error, "stamp beyond foxglove::Time's 32-bit seconds");
}

TEST(RawImage, TopicsNameTheCamera) {
  EXPECT_EQ(fx::image_topic("pocket1/hw/stereo_frame", fx::kCameras[0]), "pocket1/hw/stereo_frame/left");
  EXPECT_EQ(fx::image_topic("pocket1/hw/stereo_frame", fx::kCameras[1]), "pocket1/hw/stereo_frame/right");
}
