#pragma once
// StereoFrame -> foxglove::RawImage, so Foxglove's Image panel shows each camera of a recording.
// Foxglove recognises images by schema name alone, so the recorder writes one RawImage channel per
// camera beside the StereoFrame channel. Payloads are XCDR1 with the 4-byte encapsulation header,
// alignment measured from after the header. Nothing here allocates once the output buffer has
// grown to the frame size, throws, or reads past its input: a malformed frame is reported.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace edgeflight::foxglove {

inline constexpr std::string_view kRawImageSchemaName = "foxglove::RawImage";
inline constexpr std::string_view kStereoFrameSchemaName = "edgeflight::msg::StereoFrame";

// The OMG IDL Foxglove publishes for RawImage (foxglove/schemas, omgidl/foxglove/RawImage.idl)
// with the Time it includes defined first, so the text is self-contained in one schema record.
std::string_view raw_image_schema_idl();

// A StereoFrame payload read in place: left/right point into the payload.
struct StereoFrameView {
  std::uint64_t stamp_ns = 0;
  std::uint32_t seq = 0;
  std::uint16_t width_px = 0;
  std::uint16_t height_px = 0;
  std::span<const std::uint8_t> left;
  std::span<const std::uint8_t> right;
};

// False with a static message in `error` when the payload is not a StereoFrame whose two images
// hold exactly width_px * height_px bytes each.
bool parse_stereo_frame(std::span<const std::uint8_t> payload, StereoFrameView& out, const char*& error);

// One camera of the pair as the recorder names it: topic <stereo topic>/<suffix>, frame_id.
struct Camera {
  std::string_view suffix;
  std::string_view frame_id;
};
inline constexpr std::array<Camera, 2> kCameras{{{"left", "stereo_left"}, {"right", "stereo_right"}}};

std::string image_topic(std::string_view stereo_topic, const Camera& camera);
inline std::span<const std::uint8_t> camera_pixels(const StereoFrameView& f, std::size_t camera_index) {
  return camera_index == 0 ? f.left : f.right;
}

// Encodes a mono8 RawImage (step = width) into `out` (resized, capacity reused). False when the
// stamp does not fit foxglove::Time (seconds beyond 2^32) or pixels is not width * height bytes.
bool encode_raw_image_mono8(std::uint64_t stamp_ns, std::string_view frame_id, std::uint32_t width_px,
                            std::uint32_t height_px, std::span<const std::uint8_t> pixels,
                            std::vector<std::uint8_t>& out, const char*& error);

}  // namespace edgeflight::foxglove
