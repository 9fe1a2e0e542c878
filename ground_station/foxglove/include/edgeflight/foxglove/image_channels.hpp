#pragma once
// One foxglove::RawImage channel per camera beside every StereoFrame channel of an MCAP file, so
// Foxglove's Image panel shows the cameras (it recognises images by schema name only). efctl
// record uses it on its writer thread, under its writer mutex: the conversion never delays
// taking samples out of DDS, and it reuses one buffer. Not thread-safe.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "edgeflight/foxglove/raw_image.hpp"
#include "edgeflight/mcap/mcap.hpp"

namespace edgeflight::foxglove {

// Channel metadata of a channel the recorder derives from another: the source topic. Such a
// channel was never on the wire, so play leaves it out.
inline constexpr const char* kMetaDerivedFrom = "derived_from";

class StereoImageChannels {
 public:
  // For a StereoFrame channel `stereo_channel` on `topic`: adds the RawImage schema (once) and the
  // two camera channels. False with `error` when the writer refuses.
  bool add(mcap::Writer& writer, std::uint16_t stereo_channel, const std::string& topic, std::string& error);

  // Writes the camera images of one recorded StereoFrame. A malformed frame is counted (and the
  // first reason kept), not written; false only when the writer fails (its error says why).
  bool write(mcap::Writer& writer, std::uint16_t stereo_channel, std::uint32_t sequence, std::uint64_t log_ns,
             std::uint64_t publish_ns, std::span<const std::uint8_t> payload);

  std::uint64_t images_written() const { return images_; }
  std::uint64_t failures() const { return failures_; }
  const char* first_failure() const { return first_failure_; }
  std::size_t channel_count() const { return cameras_.size() * kCameras.size(); }

 private:
  std::uint16_t schema_ = 0;
  std::map<std::uint16_t, std::vector<std::uint16_t>> cameras_;  // stereo channel -> camera channels
  std::vector<std::uint8_t> buffer_;
  std::uint64_t images_ = 0;
  std::uint64_t failures_ = 0;
  const char* first_failure_ = nullptr;
};

}  // namespace edgeflight::foxglove
