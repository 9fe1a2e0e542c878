#include "edgeflow/edgeflow.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "edgeflow/histogram.hpp"
#include "edgeflow/horizon.hpp"
#include "edgeflow/line_fit.hpp"
#include "edgeflow/matching.hpp"
#include "edgeflow/quality.hpp"
#include "edgeflow/stereo.hpp"

namespace edgeflight::edgeflow {
namespace {

// Ranges are formatted with ostringstream (string operator+ trips a GCC 12 -Wrestrict false positive).
template <typename T>
[[noreturn]] void bad_key(const char* key, T value, char open, double lo, double hi, char close) {
  std::ostringstream os;
  os << "edgeflow config: " << key << " = " << value << " is invalid; allowed " << open << lo << ", " << hi
     << close;
  throw std::invalid_argument(os.str());
}

void require_int(const char* key, int v, int lo, int hi) {
  if (v < lo || v > hi) bad_key(key, v, '[', lo, hi, ']');
}

void require_open(const char* key, double v, double lo, double hi) {
  if (!std::isfinite(v) || !(v > lo) || !(v < hi)) bad_key(key, v, '(', lo, hi, ')');
}

// Smallest histogram that still leaves two matchable positions for the line fit.
int min_length(const Config& c) { return 2 * (c.half_window + c.search) + 2; }

}  // namespace

const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kFirstFrame: return "first_frame";
    case Status::kNullImage: return "null_image";
    case Status::kBadSize: return "bad_size";
    case Status::kSizeChanged: return "size_changed";
    case Status::kBadStamp: return "bad_stamp";
    case Status::kNoFlow: return "no_flow";
  }
  return "unknown";
}

void Config::validate() const {
  require_int("half_window", half_window, 1, kMaxHalfWindow);
  require_int("search", search, 1, kMaxSearch);
  const int need = min_length(*this);
  require_int("max_width", max_width, need, kMaxImageWidth);
  require_int("max_height", max_height, need, kMaxImageHeight);
  require_int("horizon_max", horizon_max, 1, 64);
  require_open("cross_axis_fraction", cross_axis_fraction, 0.0, 1.0);
  require_open("baseline_m", baseline_m, 0.0, 10.0);
  require_open("fov_x_rad", fov_x_rad, 0.0, M_PI);
  require_open("fov_y_rad", fov_y_rad, 0.0, M_PI);
  require_int("disparity_min_px", disparity_min_px, -(max_width / 2), max_width / 2);
  require_int("disparity_max_px", disparity_max_px, disparity_min_px + 2,
              std::min(disparity_min_px + kMaxDisparityRange - 1, max_width / 2));
  if (stereo) {
    // The fixed set of compared left bins must keep at least a third of the image.
    const int bins = (max_width - 2 + std::min(disparity_min_px, 0)) - (1 + std::max(disparity_max_px, 0)) + 1;
    if (bins < max_width / 3) {
      std::ostringstream os;
      os << "edgeflow config: disparity_min_px..disparity_max_px = " << disparity_min_px << ".."
         << disparity_max_px << " leaves " << bins << " compared bins; allowed: a range leaving >= max_width/3 = "
         << max_width / 3;
      throw std::invalid_argument(os.str());
    }
  }
  require_open("disparity_offset_px", disparity_offset_px, -max_width / 2.0, max_width / 2.0);
  require_open("min_disparity_px", min_disparity_px, 0.0, max_width / 2.0);
  require_open("texture_ref", texture_ref, 0.0, 1020.0);
  require_open("residual_ref_px", residual_ref_px, 0.0, 100.0);
}

struct EdgeFlow::AxisResult {
  bool valid = false;
  float flow_px = 0.f;
  float div = 0.f;
  float quality = 0.f;
  int horizon = 0;
  float offset_px = 0.f;
  int positions = 0;
  double dt_s = 0.0;
};

EdgeFlow::EdgeFlow(const Config& config) : config_(config) {
  config_.validate();
  ring_capacity_ = config_.horizon_max + 1;
  max_len_x_ = config_.max_width;
  max_len_y_ = config_.max_height;
  const auto cap = static_cast<std::size_t>(ring_capacity_);
  ring_x_.assign(cap * max_len_x_, 0);
  ring_y_.assign(cap * max_len_y_, 0);
  ring_t_s_.assign(cap, 0.0);
  ring_rot_.assign(cap, Shift{});
  const auto longest = static_cast<std::size_t>(std::max(max_len_x_, max_len_y_));
  right_x_.assign(static_cast<std::size_t>(max_len_x_), 0);
  disp_.assign(longest, 0.f);
  valid_.assign(longest, 0);
  contrast_.assign(longest, 0.f);
  reset();
}

void EdgeFlow::reset() {
  frames_ = 0;
  head_ = 0;
  width_ = 0;
  height_ = 0;
  prev_flow_x_ = prev_flow_y_ = 0.f;
  prev_valid_x_ = prev_valid_y_ = false;
}

double EdgeFlow::focal_x_px(int width_px) const {
  return focal_length_px(width_px > 0 ? width_px : config_.max_width, config_.fov_x_rad);
}

std::size_t EdgeFlow::state_bytes() const {
  return ring_x_.size() * sizeof(HistValue) + ring_y_.size() * sizeof(HistValue) +
         ring_t_s_.size() * sizeof(double) + ring_rot_.size() * sizeof(Shift) +
         4 * sizeof(int) + 2 * sizeof(float) + 2 * sizeof(bool);
}

std::size_t EdgeFlow::scratch_bytes() const {
  return right_x_.size() * sizeof(HistValue) + disp_.size() * sizeof(float) + valid_.size() +
         contrast_.size() * sizeof(float);
}

EdgeFlow::AxisResult EdgeFlow::match_axis(bool x_axis, int n) {
  AxisResult out;
  out.horizon = n;
  const int length = x_axis ? width_ : height_;
  const HistValue* cur = x_axis ? hist_x(slot_back(0)) : hist_y(slot_back(0));
  const HistValue* prev = x_axis ? hist_x(slot_back(n)) : hist_y(slot_back(n));
  float offset = 0.f;
  for (int k = 0; k < n; ++k) {
    const Shift& r = ring_rot_[static_cast<std::size_t>(slot_back(k))];
    offset += x_axis ? r.x_px : r.y_px;
  }
  out.offset_px = offset;
  MatchParams mp;
  mp.half_window = config_.half_window;
  mp.search = config_.search;
  mp.centre = std::isfinite(offset) ? static_cast<int>(std::lround(std::clamp(offset, -1e4f, 1e4f))) : 0;
  mp.subpixel = config_.subpixel;
  mp.method = config_.subpixel_method;
  const int matched = match_local(prev, cur, length, mp, disp_.data(), valid_.data(), contrast_.data());
  if (matched < 2) return out;
  const LineFit fit = fit_line_trimmed(disp_.data(), valid_.data(), length);
  if (!fit.valid) return out;

  double contrast_sum = 0.0;
  for (int x = 0; x < length; ++x) {
    if (valid_[static_cast<std::size_t>(x)] != 0) contrast_sum += contrast_[static_cast<std::size_t>(x)];
  }
  std::int64_t hist_sum = 0;
  for (int x = 0; x < length; ++x) hist_sum += cur[x];
  const int summed = summed_rows(config_.gradient, x_axis ? height_ : width_);
  QualityInput q;
  q.contrast = static_cast<float>(contrast_sum / fit.count);
  q.texture_per_px = static_cast<float>(static_cast<double>(hist_sum) /
                                        (static_cast<double>(length - 2) * summed * gradient_gain(config_.gradient)));
  q.rms_residual_px = static_cast<float>(fit.rms_residual);
  q.coverage = static_cast<float>(fit.count) / static_cast<float>(matched);
  q.texture_ref = config_.texture_ref;
  q.residual_ref_px = config_.residual_ref_px;
  out.quality = axis_quality(q);
  // A flat cost everywhere (no texture) gives displacement 0 at quality 0: that is no
  // measurement, not a measured standstill.
  if (!(out.quality > 0.f)) return out;
  out.valid = true;
  out.positions = fit.count;
  out.flow_px = static_cast<float>(fit.centre_value / n);
  out.div = static_cast<float>(fit.slope / n);
  out.dt_s = (ring_t_s_[static_cast<std::size_t>(slot_back(0))] - ring_t_s_[static_cast<std::size_t>(slot_back(n))]) / n;
  return out;
}

FlowResult EdgeFlow::update(const ImageView& left, const ImageView& right, const Shift& rotation_shift_px,
                            double t_s) {
  FlowResult r;
  if (left.data == nullptr) {
    r.status = Status::kNullImage;
    return r;
  }
  const int need = min_length(config_);
  if (left.width < need || left.height < need || left.width > config_.max_width ||
      left.height > config_.max_height || left.stride < left.width) {
    r.status = Status::kBadSize;
    return r;
  }
  const bool have_right = config_.stereo && right.data != nullptr;
  if (have_right && (right.width != left.width || right.height != left.height || right.stride < right.width)) {
    r.status = Status::kBadSize;
    return r;
  }
  if (!std::isfinite(t_s)) {
    r.status = Status::kBadStamp;
    return r;
  }
  bool size_changed = false;
  if (frames_ > 0 && (left.width != width_ || left.height != height_)) {
    reset();
    size_changed = true;
  }
  if (frames_ > 0 && !(t_s > ring_t_s_[static_cast<std::size_t>(head_)])) {
    r.status = Status::kBadStamp;
    return r;
  }

  // Store the new frame.
  head_ = frames_ == 0 ? 0 : (head_ + 1) % ring_capacity_;
  frames_ = std::min(frames_ + 1, ring_capacity_);
  width_ = left.width;
  height_ = left.height;
  edge_histograms(left, config_.gradient, hist_x(head_), hist_y(head_));
  ring_t_s_[static_cast<std::size_t>(head_)] = t_s;
  const bool rot_ok = std::isfinite(rotation_shift_px.x_px) && std::isfinite(rotation_shift_px.y_px);
  ring_rot_[static_cast<std::size_t>(head_)] = rot_ok ? rotation_shift_px : Shift{};

  // Stereo needs no history.
  if (have_right) {
    edge_histogram_x(right, config_.gradient, right_x_.data());
    StereoParams sp;
    sp.disparity_min_px = config_.disparity_min_px;
    sp.disparity_max_px = config_.disparity_max_px;
    sp.subpixel = config_.subpixel;
    sp.method = config_.subpixel_method;
    const StereoMatch m = match_stereo(hist_x(head_), right_x_.data(), width_, sp);
    if (m.valid) {
      r.raw_disparity_px = m.raw_disparity_px;
      const double d = m.raw_disparity_px - config_.disparity_offset_px;
      r.disparity_px = static_cast<float>(d);
      if (d >= config_.min_disparity_px) {
        r.height_m = static_cast<float>(height_from_disparity(d, config_.baseline_m, focal_x_px(width_)));
        r.height_valid = std::isfinite(r.height_m);
        r.quality_stereo = r.height_valid ? m.contrast : 0.f;
      }
    }
    if (!r.height_valid) r.height_m = std::numeric_limits<float>::quiet_NaN();
  }

  if (frames_ == 1) {
    r.status = size_changed ? Status::kSizeChanged : Status::kFirstFrame;
    return r;
  }

  const int available = frames_ - 1;
  AxisResult ax[2];
  for (int a = 0; a < 2; ++a) {
    const bool x_axis = a == 0;
    int n = 1;
    if (config_.adaptive_horizon) {
      HorizonInput hi;
      hi.own_valid = x_axis ? prev_valid_x_ : prev_valid_y_;
      hi.own_flow_px = x_axis ? prev_flow_x_ : prev_flow_y_;
      hi.other_valid = x_axis ? prev_valid_y_ : prev_valid_x_;
      hi.other_flow_px = x_axis ? prev_flow_y_ : prev_flow_x_;
      hi.other_extent_px = x_axis ? height_ : width_;
      hi.cross_axis_fraction = config_.cross_axis_fraction;
      hi.horizon_max = config_.horizon_max;
      hi.available = available;
      n = choose_horizon(hi);
    }
    ax[a] = match_axis(x_axis, n);
    // A long horizon can fail after a sudden acceleration: the previous frame is the fallback.
    if (!ax[a].valid && n > 1) ax[a] = match_axis(x_axis, 1);
  }

  r.flow_x_valid = ax[0].valid;
  r.flow_y_valid = ax[1].valid;
  r.flow_x_px = ax[0].flow_px;
  r.flow_y_px = ax[1].flow_px;
  r.div_x = ax[0].div;
  r.div_y = ax[1].div;
  r.quality_x = ax[0].quality;
  r.quality_y = ax[1].quality;
  r.horizon_x = ax[0].horizon;
  r.horizon_y = ax[1].horizon;
  r.search_offset_x_px = ax[0].offset_px;
  r.search_offset_y_px = ax[1].offset_px;
  r.valid_positions_x = ax[0].positions;
  r.valid_positions_y = ax[1].positions;
  r.dt_x_s = ax[0].dt_s;
  r.dt_y_s = ax[1].dt_s;
  const int n_long = std::max(ax[0].horizon, ax[1].horizon);
  r.dt_s = (t_s - ring_t_s_[static_cast<std::size_t>(slot_back(n_long))]) / n_long;
  r.valid = ax[0].valid && ax[1].valid;
  r.status = (ax[0].valid || ax[1].valid) ? Status::kOk : Status::kNoFlow;

  prev_valid_x_ = ax[0].valid;
  prev_valid_y_ = ax[1].valid;
  prev_flow_x_ = ax[0].flow_px;
  prev_flow_y_ = ax[1].flow_px;
  return r;
}

double velocity_from_flow(double flow_px, double height_m, double fov_rad, int width_px, double dt_s) {
  if (!std::isfinite(flow_px) || !std::isfinite(height_m) || !std::isfinite(fov_rad) || !std::isfinite(dt_s) ||
      width_px <= 0 || !(dt_s > 0.0)) {
    return 0.0;
  }
  return -height_m * std::tan(flow_px * fov_rad / width_px) / dt_s;
}

}  // namespace edgeflight::edgeflow
