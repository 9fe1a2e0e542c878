#include "edgeflight/v4l2/convert.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace edgeflight::v4l2 {

const char* to_string(PixelFormat format) {
  switch (format) {
    case PixelFormat::kGrey: return "GREY";
    case PixelFormat::kYuyv: return "YUYV";
  }
  return "?";
}

int bytes_per_pixel(PixelFormat format) { return format == PixelFormat::kYuyv ? 2 : 1; }

const char* to_string(ConvertStatus status) {
  switch (status) {
    case ConvertStatus::kOk: return "ok";
    case ConvertStatus::kNullBuffer: return "null buffer";
    case ConvertStatus::kBadDimensions: return "bad dimensions";
    case ConvertStatus::kShortBuffer: return "buffer shorter than height * stride";
  }
  return "?";
}

ConvertStatus to_gray(PixelFormat format, const std::uint8_t* src, std::size_t src_bytes, int width, int height,
                      int src_stride_bytes, std::uint8_t* dst, int dst_stride) {
  if (src == nullptr || dst == nullptr) {
    return ConvertStatus::kNullBuffer;
  }
  const int bpp = bytes_per_pixel(format);
  const int stride = src_stride_bytes == 0 ? width * bpp : src_stride_bytes;
  if (width < 1 || height < 1 || stride < width * bpp || dst_stride < width ||
      (format == PixelFormat::kYuyv && width % 2 != 0)) {
    return ConvertStatus::kBadDimensions;
  }
  const std::size_t needed = static_cast<std::size_t>(height - 1) * static_cast<std::size_t>(stride) +
                             static_cast<std::size_t>(width) * static_cast<std::size_t>(bpp);
  if (src_bytes < needed) {
    return ConvertStatus::kShortBuffer;
  }
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* in = src + static_cast<std::ptrdiff_t>(y) * stride;
    std::uint8_t* out = dst + static_cast<std::ptrdiff_t>(y) * dst_stride;
    if (format == PixelFormat::kGrey) {
      std::memcpy(out, in, static_cast<std::size_t>(width));
    } else {
      for (int x = 0; x < width; ++x) {
        out[x] = in[2 * x];  // Y0 U Y1 V: luma at even bytes
      }
    }
  }
  return ConvertStatus::kOk;
}

AreaScaler::AreaScaler(int src_width, int src_height, int dst_width, int dst_height)
    : src_w_(src_width), src_h_(src_height), dst_w_(dst_width), dst_h_(dst_height) {
  if (src_w_ < 1 || src_h_ < 1 || dst_w_ < 1 || dst_h_ < 1 || src_w_ > 16384 || src_h_ > 16384 || dst_w_ > 16384 ||
      dst_h_ > 16384) {
    throw std::invalid_argument("AreaScaler: sizes " + std::to_string(src_w_) + "x" + std::to_string(src_h_) + " -> " +
                                std::to_string(dst_w_) + "x" + std::to_string(dst_h_) + " invalid: allowed 1..16384");
  }
  build_taps(src_w_, dst_w_, taps_x_, weights_x_);
  build_taps(src_h_, dst_h_, taps_y_, weights_y_);
  rows_.assign(static_cast<std::size_t>(src_h_) * static_cast<std::size_t>(dst_w_), 0.0f);
}

void AreaScaler::build_taps(int src, int dst, std::vector<Tap>& taps, std::vector<float>& weights) {
  // In units of 1/(src*dst) of the image: output j covers [j*src, (j+1)*src), source pixel i
  // covers [i*dst, (i+1)*dst). Overlaps are integers, so the weights overlap/src are exact
  // rationals whatever the ratio.
  taps.resize(static_cast<std::size_t>(dst));
  weights.clear();
  for (int j = 0; j < dst; ++j) {
    const long long lo = static_cast<long long>(j) * src;
    const long long hi = lo + src;
    const int first = static_cast<int>(lo / dst);
    const int last = std::min(src - 1, static_cast<int>((hi - 1) / dst));
    Tap& tap = taps[static_cast<std::size_t>(j)];
    tap.first = first;
    tap.count = last - first + 1;
    tap.weights_offset = static_cast<int>(weights.size());
    for (int i = first; i <= last; ++i) {
      const long long overlap = std::min(hi, static_cast<long long>(i + 1) * dst) - std::max(lo, static_cast<long long>(i) * dst);
      weights.push_back(static_cast<float>(static_cast<double>(overlap) / static_cast<double>(src)));
    }
  }
}

ConvertStatus AreaScaler::scale(const std::uint8_t* src, int src_stride, std::uint8_t* dst, int dst_stride) {
  if (src == nullptr || dst == nullptr) {
    return ConvertStatus::kNullBuffer;
  }
  if (src_stride < src_w_ || dst_stride < dst_w_) {
    return ConvertStatus::kBadDimensions;
  }
  for (int y = 0; y < src_h_; ++y) {
    const std::uint8_t* in = src + static_cast<std::ptrdiff_t>(y) * src_stride;
    float* out = rows_.data() + static_cast<std::ptrdiff_t>(y) * dst_w_;
    for (int x = 0; x < dst_w_; ++x) {
      const Tap& tap = taps_x_[static_cast<std::size_t>(x)];
      const float* w = weights_x_.data() + tap.weights_offset;
      float sum = 0.0f;
      for (int k = 0; k < tap.count; ++k) {
        sum += w[k] * static_cast<float>(in[tap.first + k]);
      }
      out[x] = sum;
    }
  }
  for (int y = 0; y < dst_h_; ++y) {
    const Tap& tap = taps_y_[static_cast<std::size_t>(y)];
    const float* w = weights_y_.data() + tap.weights_offset;
    std::uint8_t* out = dst + static_cast<std::ptrdiff_t>(y) * dst_stride;
    for (int x = 0; x < dst_w_; ++x) {
      float sum = 0.0f;
      for (int k = 0; k < tap.count; ++k) {
        sum += w[k] * rows_[static_cast<std::size_t>(tap.first + k) * static_cast<std::size_t>(dst_w_) + static_cast<std::size_t>(x)];
      }
      const float rounded = sum + 0.5f;
      out[x] = rounded >= 255.0f ? std::uint8_t{255} : rounded <= 0.0f ? std::uint8_t{0} : static_cast<std::uint8_t>(rounded);
    }
  }
  return ConvertStatus::kOk;
}


namespace {
const FrameConverterConfig& validated(const FrameConverterConfig& c) {
  c.validate();
  return c;
}
}  // namespace

FrameConverter::FrameConverter(const FrameConverterConfig& config)
    : config_(validated(config)),
      gray_(static_cast<std::size_t>(config.input_width_px) * static_cast<std::size_t>(config.input_height_px)),
      scaler_(config.layout == StereoLayout::kSideBySide ? config.input_width_px / 2 : config.input_width_px,
              config.input_height_px, config.output_width_px, config.output_height_px) {}

ConvertStatus FrameConverter::convert(const std::uint8_t* src, std::size_t src_bytes, int src_stride_bytes,
                                      std::uint8_t* left, std::uint8_t* right) {
  const bool stereo = config_.layout == StereoLayout::kSideBySide;
  if (left == nullptr || (stereo && right == nullptr)) {
    return ConvertStatus::kNullBuffer;
  }
  const int w = config_.input_width_px;
  const ConvertStatus s = to_gray(config_.format, src, src_bytes, w, config_.input_height_px, src_stride_bytes, gray_.data(), w);
  if (s != ConvertStatus::kOk) {
    return s;
  }
  const int out_w = config_.output_width_px;
  if (!stereo) {
    return scaler_.scale(gray_.data(), w, left, out_w);
  }
  const std::uint8_t* left_half = gray_.data();
  const std::uint8_t* right_half = gray_.data() + w / 2;
  if (config_.left_camera_is_right_half) {
    std::swap(left_half, right_half);
  }
  const ConvertStatus l = scaler_.scale(left_half, w, left, out_w);
  return l != ConvertStatus::kOk ? l : scaler_.scale(right_half, w, right, out_w);
}

}  // namespace edgeflight::v4l2
