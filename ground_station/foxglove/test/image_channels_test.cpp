// The camera channels beside a StereoFrame channel, through a real MCAP file: names, schema,
// metadata, timing and sequence of the frame, decodable images; malformed frames counted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>

#include "edgeflight/foxglove/image_channels.hpp"
#include "edgeflight/introspection/cdr.hpp"

namespace fx = edgeflight::foxglove;
namespace intro = edgeflight::introspection;
namespace mc = edgeflight::mcap;
using V = intro::Value;

namespace {

std::vector<std::uint8_t> frame(std::uint32_t seq, std::uint16_t w, std::uint16_t h, std::size_t right_n) {
  V f = V::make_struct();
  f.add("stamp_ns", V::make_uint(5'000'000'000ull + seq));
  f.add("seq", V::make_uint(seq));
  f.add("width_px", V::make_uint(w));
  f.add("height_px", V::make_uint(h));
  f.add("exposure_s", V::make_float(0.0));
  f.add("source", V::make_string("sim"));
  f.add("left", V::make_bytes(std::vector<std::uint8_t>(std::size_t{w} * h, static_cast<std::uint8_t>(seq))));
  f.add("right", V::make_bytes(std::vector<std::uint8_t>(right_n, static_cast<std::uint8_t>(100 + seq))));
  std::vector<std::uint8_t> out;
  std::string error;
  EXPECT_TRUE(intro::encode_cdr(intro::builtin_registry(), std::string(fx::kStereoFrameSchemaName), f, out, error)) << error;
  return out;
}

}  // namespace

TEST(StereoImageChannels, WritesBothCamerasOfEveryWellFormedFrame) {
  const auto path = std::filesystem::temp_directory_path() / ("image_channels_test_" + std::to_string(::getpid()) + ".mcap");
  const auto& reg = intro::builtin_registry();
  const std::string type(fx::kStereoFrameSchemaName);
  fx::StereoImageChannels images;
  {
    mc::Writer w;
    ASSERT_TRUE(w.open(path.string(), {}));
    const auto stereo = w.add_channel(w.add_schema(type, "omgidl", *reg.schema_text(type)), "pocket1/hw/stereo_frame", "cdr", {});
    std::string error;
    ASSERT_TRUE(images.add(w, stereo, "pocket1/hw/stereo_frame", error)) << error;
    EXPECT_EQ(images.channel_count(), 2u);
    for (std::uint32_t seq = 0; seq < 4; ++seq) {
      const auto payload = frame(seq, 4, 2, seq == 2 ? 7 : 8);  // frame 2: right image one byte short
      ASSERT_TRUE(w.write(stereo, seq, 1000 + seq, 900 + seq, payload));
      ASSERT_TRUE(images.write(w, stereo, seq, 1000 + seq, 900 + seq, payload));
    }
    // A channel without cameras is left alone.
    ASSERT_TRUE(images.write(w, static_cast<std::uint16_t>(stereo + 100), 0, 0, 0, frame(9, 4, 2, 8)));
    ASSERT_TRUE(w.close());
  }
  EXPECT_EQ(images.images_written(), 6u);
  EXPECT_EQ(images.failures(), 1u);
  EXPECT_STREQ(images.first_failure(), "StereoFrame image size is not width_px * height_px");

  mc::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error)) << error;
  std::map<std::string, std::vector<std::uint32_t>> seqs;
  r.read([&](const mc::MessageView& m) {
    if (m.schema->name != fx::kRawImageSchemaName) return true;
    EXPECT_EQ(m.schema->encoding, "omgidl");
    EXPECT_EQ(m.channel->message_encoding, "cdr");
    EXPECT_EQ(m.channel->metadata.at(fx::kMetaDerivedFrom), "pocket1/hw/stereo_frame");
    EXPECT_EQ(m.log_time_ns, 1000 + m.sequence);
    EXPECT_EQ(m.publish_time_ns, 900 + m.sequence);
    intro::TypeRegistry schema;
    schema.add_idl("RawImage", std::string(m.schema->data.begin(), m.schema->data.end()));
    const auto d = intro::decode_cdr(schema, fx::kRawImageSchemaName, m.data);
    EXPECT_TRUE(d.ok) << d.error;
    const bool left = m.channel->topic.ends_with("/left");
    EXPECT_EQ(d.value.find("frame_id")->s, left ? "stereo_left" : "stereo_right");
    EXPECT_EQ(d.value.find("timestamp.nsec")->u, m.sequence);
    EXPECT_EQ(d.value.find("data")->bytes,
              std::vector<std::uint8_t>(8, static_cast<std::uint8_t>(left ? m.sequence : 100 + m.sequence)));
    seqs[m.channel->topic].push_back(m.sequence);
    return true;
  });
  const std::vector<std::uint32_t> good = {0, 1, 3};
  EXPECT_EQ(seqs["pocket1/hw/stereo_frame/left"], good);
  EXPECT_EQ(seqs["pocket1/hw/stereo_frame/right"], good);
  std::filesystem::remove(path);
}
