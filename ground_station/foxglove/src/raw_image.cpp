#include "edgeflight/foxglove/raw_image.hpp"

#include <cstring>

namespace edgeflight::foxglove {

namespace {

// Field for field Foxglove's foxglove/Time.idl and foxglove/RawImage.idl; the #include of Time
// is replaced by its definition because a schema record cannot include another.
constexpr std::string_view kRawImageIdl = R"(// foxglove::RawImage as Foxglove publishes it (foxglove/schemas, omgidl), with foxglove::Time inline.
module foxglove {

// A timestamp composed of seconds and nanoseconds
struct Time {
  uint32 sec;
  uint32 nsec;
};

// A raw image
struct RawImage {
  // Timestamp of image
  Time timestamp;

  // Frame of reference for the image
  string frame_id;

  // Image width in pixels
  uint32 width;

  // Image height in pixels
  uint32 height;

  // Encoding of the raw image data (here mono8)
  string encoding;

  // Byte length of a single row
  uint32 step;

  // Raw image data
  sequence<uint8> data;
};

};
)";

constexpr std::size_t kHeaderBytes = 4;
constexpr std::size_t kMaxImageBytes = 640 * 480;  // StereoFrame.idl MAX_IMAGE_BYTES
constexpr std::size_t kMaxSourceChars = 31;        // string<31>

// Reads CDR primitives from after the encapsulation header; every read is bounds-checked.
class Reader {
 public:
  Reader(std::span<const std::uint8_t> body, bool little) : body_(body), little_(little) {}

  template <typename T>
  bool read(T& v) {
    if (!align(sizeof(T)) || body_.size() - pos_ < sizeof(T)) return false;
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, body_.data() + pos_, sizeof(T));
    if (!little_) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    std::memcpy(&v, b, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool bytes(std::size_t n, std::span<const std::uint8_t>& out) {
    if (body_.size() - pos_ < n) return false;
    out = body_.subspan(pos_, n);
    pos_ += n;
    return true;
  }

 private:
  bool align(std::size_t n) {
    const std::size_t padded = (pos_ + n - 1) / n * n;
    if (padded > body_.size()) return false;
    pos_ = padded;
    return true;
  }
  std::span<const std::uint8_t> body_;
  std::size_t pos_ = 0;
  bool little_;
};

class Writer {
 public:
  explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
  void u32(std::uint32_t v) {
    pad(4);
    const std::size_t at = grow(4);
    for (int i = 0; i < 4; ++i) out_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void string(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    const std::size_t at = grow(s.size() + 1);
    std::memcpy(out_.data() + at, s.data(), s.size());
    out_[at + s.size()] = 0;
  }
  void bytes(std::span<const std::uint8_t> b) {
    u32(static_cast<std::uint32_t>(b.size()));
    const std::size_t at = grow(b.size());
    if (!b.empty()) std::memcpy(out_.data() + at, b.data(), b.size());
  }

 private:
  void pad(std::size_t n) {
    const std::size_t body = out_.size() - kHeaderBytes;
    const std::size_t padded = (body + n - 1) / n * n;
    out_.resize(kHeaderBytes + padded, 0);
  }
  std::size_t grow(std::size_t n) {
    const std::size_t at = out_.size();
    out_.resize(at + n);
    return at;
  }
  std::vector<std::uint8_t>& out_;
};

}  // namespace

std::string_view raw_image_schema_idl() { return kRawImageIdl; }

std::string image_topic(std::string_view stereo_topic, const Camera& camera) {
  std::string t(stereo_topic);
  t += '/';
  t += camera.suffix;
  return t;
}

bool parse_stereo_frame(std::span<const std::uint8_t> payload, StereoFrameView& out, const char*& error) {
  if (payload.size() < kHeaderBytes || payload[0] != 0 || (payload[1] != 0 && payload[1] != 1)) {
    error = "no CDR encapsulation header";
    return false;
  }
  Reader r(payload.subspan(kHeaderBytes), payload[1] == 1);
  float exposure_s = 0.0f;
  std::uint32_t source_len = 0;
  if (!r.read(out.stamp_ns) || !r.read(out.seq) || !r.read(out.width_px) || !r.read(out.height_px) ||
      !r.read(exposure_s) || !r.read(source_len)) {
    error = "truncated StereoFrame header";
    return false;
  }
  std::span<const std::uint8_t> skipped;
  if (source_len == 0 || source_len > kMaxSourceChars + 1 || !r.bytes(source_len, skipped)) {
    error = "bad StereoFrame source string";
    return false;
  }
  const std::size_t expected = static_cast<std::size_t>(out.width_px) * out.height_px;
  for (auto* image : {&out.left, &out.right}) {
    std::uint32_t n = 0;
    if (!r.read(n) || n > kMaxImageBytes || !r.bytes(n, *image)) {
      error = "truncated StereoFrame image";
      return false;
    }
    if (n != expected) {
      error = "StereoFrame image size is not width_px * height_px";
      return false;
    }
  }
  return true;
}

bool encode_raw_image_mono8(std::uint64_t stamp_ns, std::string_view frame_id, std::uint32_t width_px,
                            std::uint32_t height_px, std::span<const std::uint8_t> pixels,
                            std::vector<std::uint8_t>& out, const char*& error) {
  const std::uint64_t sec = stamp_ns / 1'000'000'000ull;
  if (sec > UINT32_MAX) {
    error = "stamp beyond foxglove::Time's 32-bit seconds";
    return false;
  }
  if (pixels.size() != static_cast<std::uint64_t>(width_px) * height_px) {
    error = "image is not width * height bytes";
    return false;
  }
  out.assign({0x00, 0x01, 0x00, 0x00});  // CDR, little endian
  Writer w(out);
  w.u32(static_cast<std::uint32_t>(sec));
  w.u32(static_cast<std::uint32_t>(stamp_ns % 1'000'000'000ull));
  w.string(frame_id);
  w.u32(width_px);
  w.u32(height_px);
  w.string("mono8");
  w.u32(width_px);  // step: rows are packed
  w.bytes(pixels);
  return true;
}

}  // namespace edgeflight::foxglove
