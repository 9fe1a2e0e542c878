#pragma once
// Pure conversions from camera buffers to the 8-bit gray images the stack uses: GREY and YUYV
// to gray, mono or side-by-side stereo split, and area-averaged resampling to a configured
// size. All output goes into caller buffers; the classes preallocate at construction, so the
// per-frame calls never allocate. Bad sizes are reported by status, never by a crash.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/config/param.hpp"

namespace edgeflight::v4l2 {

enum class PixelFormat : std::uint8_t {
  kGrey,  // V4L2_PIX_FMT_GREY: one byte per pixel
  kYuyv,  // V4L2_PIX_FMT_YUYV: Y0 U Y1 V per two pixels; gray = luma
};
const char* to_string(PixelFormat format);
int bytes_per_pixel(PixelFormat format);  // 1 for GREY, 2 for YUYV

enum class ConvertStatus : std::uint8_t {
  kOk,
  kNullBuffer,
  kBadDimensions,  // width/height/stride inconsistent or odd YUYV width
  kShortBuffer,    // fewer bytes than height * stride
};
const char* to_string(ConvertStatus status);

// Gray from one camera buffer at full resolution. `src_stride_bytes` is V4L2's bytesperline
// (0 = tightly packed); `dst_stride` >= width.
ConvertStatus to_gray(PixelFormat format, const std::uint8_t* src, std::size_t src_bytes, int width, int height,
                      int src_stride_bytes, std::uint8_t* dst, int dst_stride);

// Exact area averaging from src_w x src_h to dst_w x dst_h (any ratio, either direction): each
// output pixel is the mean of the source area it covers, fractional pixels weighted by the
// covered fraction. Separable; weights precomputed once.
class AreaScaler {
 public:
  AreaScaler(int src_width, int src_height, int dst_width, int dst_height);  // std::invalid_argument if < 1
  int src_width() const { return src_w_; }
  int src_height() const { return src_h_; }
  int dst_width() const { return dst_w_; }
  int dst_height() const { return dst_h_; }
  // src: src_w x src_h bytes with `src_stride`; dst: dst_w x dst_h with `dst_stride`.
  ConvertStatus scale(const std::uint8_t* src, int src_stride, std::uint8_t* dst, int dst_stride);

 private:
  struct Tap {  // one output sample = sum over `count` source samples from `first`
    int first = 0;
    int count = 0;
    int weights_offset = 0;
  };
  static void build_taps(int src, int dst, std::vector<Tap>& taps, std::vector<float>& weights);

  int src_w_, src_h_, dst_w_, dst_h_;
  std::vector<Tap> taps_x_, taps_y_;
  std::vector<float> weights_x_, weights_y_;
  std::vector<float> rows_;  // horizontal pass result: src_h x dst_w
};

enum class StereoLayout : std::uint8_t {
  kMono,        // one camera; `right` output is left untouched
  kSideBySide,  // the frame holds two cameras next to each other, each half as wide
};

struct FrameConverterConfig {
  int input_width_px = 640;   // whole camera frame, as negotiated with the driver
  int input_height_px = 480;
  PixelFormat format = PixelFormat::kYuyv;
  StereoLayout layout = StereoLayout::kMono;
  bool left_camera_is_right_half = false;  // the TU Delft stereo board puts the left camera right
  int output_width_px = 128;  // per camera
  int output_height_px = 96;

  template <class V>
  void visit(V& v) {
    v("input_width_px", input_width_px, {.unit = "px", .min = 2, .max = 8192, .doc = "whole camera frame width"});
    v("input_height_px", input_height_px, {.unit = "px", .min = 1, .max = 8192, .doc = "whole camera frame height"});
    v.check("input_width_px", input_width_px, format != PixelFormat::kYuyv || input_width_px % 2 == 0, "an even width for YUYV");
    v.check("input_width_px", input_width_px, layout != StereoLayout::kSideBySide || input_width_px % 2 == 0,
            "an even width for side-by-side stereo");
    v.choice("format", format, {{"grey", PixelFormat::kGrey}, {"yuyv", PixelFormat::kYuyv}}, {.doc = "driver pixel format"});
    v.choice("layout", layout, {{"mono", StereoLayout::kMono}, {"side_by_side", StereoLayout::kSideBySide}}, {.doc = "cameras in the frame"});
    v("left_camera_is_right_half", left_camera_is_right_half, {.doc = "side by side: the left camera is the right half"});
    // 640x480 per camera: the StereoFrame message bound.
    v("output_width_px", output_width_px, {.unit = "px", .min = 1, .max = 640, .doc = "output width per camera"});
    v("output_height_px", output_height_px, {.unit = "px", .min = 1, .max = 480, .doc = "output height per camera"});
  }
  void validate() const { config::validate(*this); }  // ConfigError naming the key, the value and the range
};

// The whole per-frame path: camera buffer -> gray -> split -> area-averaged to the output size.
class FrameConverter {
 public:
  explicit FrameConverter(const FrameConverterConfig& config);  // validates, preallocates
  const FrameConverterConfig& config() const { return config_; }
  // `left` (and for stereo `right`) receive output_width x output_height bytes, stride = width.
  ConvertStatus convert(const std::uint8_t* src, std::size_t src_bytes, int src_stride_bytes, std::uint8_t* left,
                        std::uint8_t* right);

 private:
  FrameConverterConfig config_;
  std::vector<std::uint8_t> gray_;  // full input frame, gray
  AreaScaler scaler_;
};

}  // namespace edgeflight::v4l2
