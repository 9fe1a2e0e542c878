#include "record_images.hpp"

namespace edgeflight::efctl::recording {

namespace fx = edgeflight::foxglove;

bool StereoImageChannels::add(mcap::Writer& writer, std::uint16_t stereo_channel, const std::string& topic,
                              std::string& error) {
  if (schema_ == 0) schema_ = writer.add_schema(fx::kRawImageSchemaName, "omgidl", fx::raw_image_schema_idl());
  if (schema_ == 0) {
    error = writer.error();
    return false;
  }
  std::vector<std::uint16_t> channels;
  for (const auto& camera : fx::kCameras) {
    const std::uint16_t id = writer.add_channel(schema_, fx::image_topic(topic, camera), "cdr",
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
  fx::StereoFrameView frame;
  const char* why = nullptr;
  bool ok = fx::parse_stereo_frame(payload, frame, why);
  for (std::size_t c = 0; ok && c < fx::kCameras.size(); ++c) {
    ok = fx::encode_raw_image_mono8(frame.stamp_ns, fx::kCameras[c].frame_id, frame.width_px, frame.height_px,
                                    fx::camera_pixels(frame, c), buffer_, why);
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

}  // namespace edgeflight::efctl::recording
