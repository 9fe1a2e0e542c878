#include "edgeflight/foxglove/image_channels.hpp"

namespace edgeflight::foxglove {

bool StereoImageChannels::add(mcap::Writer& writer, std::uint16_t stereo_channel, const std::string& topic,
                              std::string& error) {
  if (schema_ == 0) schema_ = writer.add_schema(kRawImageSchemaName, "omgidl", raw_image_schema_idl());
  if (schema_ == 0) {
    error = writer.error();
    return false;
  }
  std::vector<std::uint16_t> channels;
  for (const auto& camera : kCameras) {
    const std::uint16_t id = writer.add_channel(schema_, image_topic(topic, camera), "cdr",
                                                {{kMetaDerivedFrom, topic}, {"frame_id", std::string(camera.frame_id)}});
    if (id == 0) {
      error = writer.error();
      return false;
    }
    channels.push_back(id);
  }
  cameras_[stereo_channel] = std::move(channels);
  return true;
}

bool StereoImageChannels::write(mcap::Writer& writer, std::uint16_t stereo_channel, std::uint32_t sequence,
                                std::uint64_t log_ns, std::uint64_t publish_ns, std::span<const std::uint8_t> payload) {
  const auto it = cameras_.find(stereo_channel);
  if (it == cameras_.end()) return true;
  StereoFrameView frame;
  const char* why = nullptr;
  bool ok = parse_stereo_frame(payload, frame, why);
  for (std::size_t c = 0; ok && c < kCameras.size(); ++c) {
    ok = encode_raw_image_mono8(frame.stamp_ns, kCameras[c].frame_id, frame.width_px, frame.height_px,
                                    camera_pixels(frame, c), buffer_, why);
    if (!ok) break;
    if (!writer.write(it->second[c], sequence, log_ns, publish_ns, buffer_)) return false;
    ++images_;
  }
  if (!ok) {
    ++failures_;
    if (first_failure_ == nullptr) first_failure_ = why;
  }
  return true;
}

}  // namespace edgeflight::foxglove
