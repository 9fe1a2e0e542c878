#include "edgeflight/edgeflow/edgeflow.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "edgeflight/edgeflow/histogram.hpp"
#include "edgeflight/edgeflow/horizon.hpp"
#include "edgeflight/edgeflow/line_fit.hpp"
#include "edgeflight/edgeflow/matching.hpp"
#include "edgeflight/edgeflow/quality.hpp"
#include "edgeflight/edgeflow/refine.hpp"
#include "edgeflight/edgeflow/stereo.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace edgeflight::edgeflow {
namespace {

// Sum of v[x] over valid[x] != 0 as four partial sums, lane x % 4 (a single float accumulator is a
// serial add chain); the SSE2 path adds in the same lane order, so both give identical sums.
double masked_sum4(const float* v, const std::uint8_t* valid, int length) {
  float cs[4] = {0.f, 0.f, 0.f, 0.f};
  int x = 0;
#if defined(__SSE2__)
  __m128 acc = _mm_setzero_ps();
  const __m128i zero = _mm_setzero_si128();
  for (; x + 4 <= length; x += 4) {
    std::int32_t bytes;
    std::memcpy(&bytes, valid + x, sizeof bytes);
    // 0xFF.. where valid != 0: widen the 4 bytes to 4 lanes of 32 bits.
    const __m128i b = _mm_cvtsi32_si128(bytes);
    const __m128i is0 = _mm_cmpeq_epi8(b, zero);
    const __m128i w = _mm_unpacklo_epi16(_mm_unpacklo_epi8(is0, is0), _mm_unpacklo_epi8(is0, is0));
    acc = _mm_add_ps(acc, _mm_andnot_ps(_mm_castsi128_ps(w), _mm_loadu_ps(v + x)));
  }
  _mm_storeu_ps(cs, acc);
#endif
  for (; x < length; ++x) cs[x & 3] += valid[x] != 0 ? v[x] : 0.f;
  return static_cast<double>(cs[0] + cs[1]) + static_cast<double>(cs[2] + cs[3]);
}

// int32 histogram -> uint16 ring entry (sum >> shift fits by construction). The common shift 0
// gets its own loop: a variable shift count keeps the narrowing loop from vectorising well.
// Widening/narrowing/summing loops are cloned for AVX2 (SSE2 has no packusdw / 8-lane widen).
__attribute__((target_clones("avx2", "default"))) void narrow_hist(const HistValue* __restrict h, int length,
                                                                   int shift, std::uint16_t* __restrict out) {
  if (shift == 0) {
    for (int i = 0; i < length; ++i) out[i] = static_cast<std::uint16_t>(h[i]);
  } else {
    for (int i = 0; i < length; ++i) out[i] = static_cast<std::uint16_t>(h[i] >> shift);
  }
}

// The two compared ring histograms widened to int32; returns the sum of the full current histogram
// (int32: at most 640 bins of <= 480 * 1020 (Sobel) = 3.1e8 < 2^31).
__attribute__((target_clones("avx2", "default"))) std::int32_t widen_pair(
    const std::uint16_t* __restrict prev, const std::uint16_t* __restrict cur, const HistValue* __restrict full,
    int length, HistValue* __restrict prev_out, HistValue* __restrict cur_out) {
  for (int i = 0; i < length; ++i) prev_out[i] = prev[i];
  for (int i = 0; i < length; ++i) cur_out[i] = cur[i];
  std::int32_t sum = 0;
  for (int i = 0; i < length; ++i) sum += full[i];
  return sum;
}

// |central difference| of one image row, ends 0 (one line of the central-difference x histogram).
__attribute__((target_clones("avx2", "default"))) void row_gradient(const std::uint8_t* __restrict r, int length,
                                                                    HistValue* __restrict out) {
  out[0] = 0;
  out[length - 1] = 0;
  for (int i = 1; i < length - 1; ++i) out[i] = std::abs(static_cast<int>(r[i + 1]) - static_cast<int>(r[i - 1]));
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

void Config::validate() const { config::validate(*this); }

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
  // Largest possible bin: every summed pixel at the maximal gradient.
  const std::int64_t max_bin = static_cast<std::int64_t>(std::max(config_.max_width, config_.max_height)) * 255 *
                               gradient_gain(config_.gradient);
  hist_shift_ = 0;
  while ((max_bin >> hist_shift_) > 65535) ++hist_shift_;
  strip_depth_ = config_.cross_compensation_px;
  const auto cap = static_cast<std::size_t>(ring_capacity_);
  const auto lx = static_cast<std::size_t>(max_len_x_);
  const auto ly = static_cast<std::size_t>(max_len_y_);
  ring_x_.assign(cap * lx, 0);
  ring_y_.assign(cap * ly, 0);
  ring_t_s_.assign(cap, 0.0);
  ring_rot_.assign(cap, Shift{});
  strips_.assign(2 * 2 * static_cast<std::size_t>(strip_depth_) * (lx + ly), 0);
  const std::size_t longest = std::max(lx, ly);
  cur_x_.assign(lx, 0);
  cur_y_.assign(ly, 0);
  right_x_.assign(lx, 0);
  prev_buf_.assign(longest, 0);
  cur_buf_.assign(longest, 0);
  disp_.assign(longest, 0.f);
  valid_.assign(longest, 0);
  contrast_.assign(longest, 0.f);
  band_x_.assign(cap * lx, 0);
  band_y_.assign(cap * ly, 0);
  band_side_.assign(2 * cap, 0);
  band_depth_.assign(2 * cap, 0);
  ring_flow_.assign(cap, Shift{});
  band_tmp_.assign(longest, 0);
  band_tmp2_.assign(longest, 0);
  reset();
}

void EdgeFlow::reset() {
  frames_ = 0;
  head_ = 0;
  width_ = 0;
  height_ = 0;
  prev_flow_x_ = prev_flow_y_ = 0.f;
  prev_valid_x_ = prev_valid_y_ = false;
  strip_rows_depth_[0] = strip_rows_depth_[1] = 0;
  strip_cols_depth_[0] = strip_cols_depth_[1] = 0;
  strip_cur_ = 0;
  std::fill(band_side_.begin(), band_side_.end(), std::int8_t{0});
}

double EdgeFlow::focal_x_px(int width_px) const {
  return focal_length_px(width_px > 0 ? width_px : config_.max_width, config_.fov_x_rad);
}

std::size_t EdgeFlow::state_bytes() const {
  const std::size_t one_strip_set = strips_.size() / 2 * sizeof(std::uint16_t);
  return (ring_x_.size() + ring_y_.size()) * sizeof(std::uint16_t) + ring_t_s_.size() * sizeof(double) +
         ring_rot_.size() * sizeof(Shift) + one_strip_set +
         (band_x_.size() + band_y_.size()) * sizeof(std::uint16_t) + band_side_.size() + band_depth_.size() +
         ring_flow_.size() * sizeof(Shift) + 4 * sizeof(bool) + 5 * sizeof(int) +
         2 * sizeof(float) + 2 * sizeof(bool);
}

std::size_t EdgeFlow::scratch_bytes() const {
  const std::size_t one_strip_set = strips_.size() / 2 * sizeof(std::uint16_t);
  return one_strip_set +
         (cur_x_.size() + cur_y_.size() + right_x_.size() + prev_buf_.size() + cur_buf_.size()) * sizeof(HistValue) +
         (disp_.size() + contrast_.size()) * sizeof(float) + valid_.size() +
         (band_tmp_.size() + band_tmp2_.size()) * sizeof(HistValue);
}

std::uint16_t* EdgeFlow::ring_hist(bool x_axis, int slot) {
  return x_axis ? ring_x_.data() + static_cast<std::size_t>(slot) * max_len_x_
                : ring_y_.data() + static_cast<std::size_t>(slot) * max_len_y_;
}

std::uint16_t* EdgeFlow::strip(int set, int side, int k) {
  const std::size_t d = static_cast<std::size_t>(strip_depth_);
  const std::size_t lx = static_cast<std::size_t>(max_len_x_);
  const std::size_t ly = static_cast<std::size_t>(max_len_y_);
  std::uint16_t* base = strips_.data() + static_cast<std::size_t>(set) * 2 * d * (lx + ly);
  const std::size_t kk = static_cast<std::size_t>(k - 1);
  switch (side) {
    case 0: return base + kk * lx;
    case 1: return base + d * lx + kk * lx;
    case 2: return base + 2 * d * lx + kk * ly;
    default: return base + 2 * d * lx + d * ly + kk * ly;
  }
}

void EdgeFlow::compute_strips(const ImageView& img, int set, int rows_depth, int cols_depth) {
  strip_rows_depth_[set] = rows_depth;
  strip_cols_depth_[set] = cols_depth;
  if (rows_depth > 0) {
    edge_strips(img, config_.gradient, rows_depth, hist_shift_, strip(set, 0, 1), strip(set, 1, 1), max_len_x_,
                nullptr, nullptr, max_len_y_);
  }
  if (cols_depth > 0) {
    edge_strips(img, config_.gradient, cols_depth, hist_shift_, nullptr, nullptr, max_len_x_, strip(set, 2, 1),
                strip(set, 3, 1), max_len_y_);
  }
}

int EdgeFlow::horizon_for(bool x_axis, int available) const {
  if (!config_.adaptive_horizon) return 1;
  HorizonInput hi;
  hi.own_valid = x_axis ? prev_valid_x_ : prev_valid_y_;
  hi.own_flow_px = x_axis ? prev_flow_x_ : prev_flow_y_;
  hi.other_valid = x_axis ? prev_valid_y_ : prev_valid_x_;
  hi.other_flow_px = x_axis ? prev_flow_y_ : prev_flow_x_;
  hi.other_extent_px = x_axis ? height_ : width_;
  hi.cross_axis_fraction = config_.cross_axis_fraction;
  hi.horizon_max = config_.horizon_max;
  hi.available = available;
  return choose_horizon(hi);
}

// Deep enough for the shift predicted from the other axis's latest flow (margin for acceleration).
// None where band compensation takes over (clearly above its threshold).
int EdgeFlow::strip_depth_for(bool valid, float flow_px) const {
  const float mag = std::abs(flow_px);
  if (!valid || !(mag >= 0.5f * config_.cross_compensation_min_px)) return 0;
  if (config_.band_compensation_fraction > 0.f && mag >= 1.25f * config_.band_compensation_min_px) return 0;
  return std::min(strip_depth_, static_cast<int>(std::ceil(1.5f * mag)) + 1);
}

// The band of the current frame (head_) for a later long-horizon comparison: only while this axis
// is slow (it will want n >= 2) and the other axis fast; deep enough for the other axis's
// predicted shift over the horizon this axis will want (25 % margin), capped.
void EdgeFlow::store_band(const ImageView& img, bool x_axis) {
  const std::size_t k = static_cast<std::size_t>(head_) * 2 + (x_axis ? 0 : 1);
  band_side_[k] = 0;
  if (!(config_.band_compensation_fraction > 0.f) || !config_.adaptive_horizon) return;
  const bool own_valid = x_axis ? prev_valid_x_ : prev_valid_y_;
  const bool other_valid = x_axis ? prev_valid_y_ : prev_valid_x_;
  const float own = std::abs(x_axis ? prev_flow_x_ : prev_flow_y_);
  const float other = x_axis ? prev_flow_y_ : prev_flow_x_;
  if (!own_valid || !other_valid || !std::isfinite(own) || !(std::abs(other) >= config_.band_compensation_min_px)) return;
  const int extent = x_axis ? height_ : width_;
  const int max_depth = std::min(255, static_cast<int>(config_.band_compensation_fraction * static_cast<float>(extent)));
  const int n_own = own * static_cast<float>(config_.horizon_max) > 1.f ? static_cast<int>(std::ceil(1.0f / own))
                                                                       : config_.horizon_max;
  const int depth = std::min(max_depth, static_cast<int>(std::ceil(1.25f * std::abs(other) * static_cast<float>(n_own))) + 2);
  if (depth < 2) return;
  // Content moving toward +other: the last lines leave the view.
  const int side = other > 0.f ? 1 : -1;
  const int b0 = side > 0 ? extent - depth : 0;
  HistValue* tmp = band_tmp_.data();
  if (x_axis) {
    edge_band_x(img, config_.gradient, b0, b0 + depth, tmp);
  } else {
    edge_band_y(img, config_.gradient, b0, b0 + depth, tmp);
  }
  std::uint16_t* out = x_axis ? band_x_.data() + static_cast<std::size_t>(head_) * max_len_x_
                              : band_y_.data() + static_cast<std::size_t>(head_) * max_len_y_;
  const int length = x_axis ? width_ : height_;
  narrow_hist(tmp, length, hist_shift_, out);
  band_side_[k] = static_cast<std::int8_t>(side);
  band_depth_[k] = static_cast<std::uint8_t>(depth);
}

// Longest horizon n >= 2 (up to the paper rule's) whose earlier frame kept a band on the side the
// other axis's total shift S over the n frames points to, deep enough for |S| (+1 for the
// fractional line). 0 if none. S sums the per-frame flows of the frames in between (other_now_px
// for the current frame).
int EdgeFlow::band_horizon(bool x_axis, float other_now_px, float& total_shift_px) const {
  if (!(config_.band_compensation_fraction > 0.f) || !config_.adaptive_horizon) return 0;
  const bool own_valid = x_axis ? prev_valid_x_ : prev_valid_y_;
  const float own = std::abs(x_axis ? prev_flow_x_ : prev_flow_y_);
  if (!own_valid || !std::isfinite(own) || !std::isfinite(other_now_px)) return 0;
  const int n_max = std::min(config_.horizon_max, frames_ - 1);
  const int n_own = own * static_cast<float>(n_max) > 1.f ? static_cast<int>(std::ceil(1.0f / own)) : n_max;
  float s = other_now_px;
  int best = 0;
  for (int n = 1; n <= n_own; ++n) {
    if (n >= 2) {
      const Shift& f = ring_flow_[static_cast<std::size_t>(slot_back(n - 1))];
      const float fo = x_axis ? f.y_px : f.x_px;
      if (!std::isfinite(fo)) break;
      s += fo;
    }
    const std::size_t k = static_cast<std::size_t>(slot_back(n)) * 2 + (x_axis ? 0 : 1);
    const int side = band_side_[k];
    if (side == 0 || (s > 0.f) != (side > 0) || !(std::abs(s) + 1.f <= static_cast<float>(band_depth_[k]))) continue;
    best = n;
    total_shift_px = s;
  }
  return best;
}

EdgeFlow::AxisResult EdgeFlow::match_axis(bool x_axis, int n, float other_shift_px, bool band,
                                          const ImageView* img) {
  AxisResult out;
  out.horizon = n;
  const int length = x_axis ? width_ : height_;
  const std::int32_t hist_sum = widen_pair(ring_hist(x_axis, slot_back(n)), ring_hist(x_axis, slot_back(0)),
                                            x_axis ? cur_x_.data() : cur_y_.data(), length, prev_buf_.data(),
                                            cur_buf_.data());
  if (band && img != nullptr) {
    // Earlier frame: its histogram without its band (lines [0, E-M) for S > 0, [M, E) for S < 0).
    // Current frame: the same scene lines, shifted by S = k + f: linear interpolation between the
    // line ranges shifted by k and k + 1, each = full - (lines before) - (lines after).
    const int slot = slot_back(n);
    const std::size_t key = static_cast<std::size_t>(slot) * 2 + (x_axis ? 0 : 1);
    const int depth = band_depth_[key];
    const int extent = x_axis ? height_ : width_;
    const std::uint16_t* bnd = x_axis ? band_x_.data() + static_cast<std::size_t>(slot) * max_len_x_
                                      : band_y_.data() + static_cast<std::size_t>(slot) * max_len_y_;
    for (int i = 0; i < length; ++i) prev_buf_[static_cast<std::size_t>(i)] -= bnd[i];
    const float a = std::abs(other_shift_px);
    const int k = static_cast<int>(a);
    const float f = a - static_cast<float>(k);
    // Lines of the current frame kept for shift k: [k, k + E - M) (S > 0) or [M - k, E - k) (S < 0);
    // for shift k + 1 one line moves in at one end and one out at the other.
    const int lo = other_shift_px > 0.f ? k : depth - k;
    const int hi = lo + extent - depth;
    const int line_in = other_shift_px > 0.f ? hi : lo - 1;   // joins at shift k + 1
    const int line_out = other_shift_px > 0.f ? lo : hi - 1;  // leaves at shift k + 1
    const auto band_fn = [&](int b0, int b1, HistValue* o) {
      if (x_axis) {
        edge_band_x(*img, config_.gradient, b0, b1, o);
      } else {
        edge_band_y(*img, config_.gradient, b0, b1, o);
      }
    };
    const HistValue* full = x_axis ? cur_x_.data() : cur_y_.data();
    HistValue* t1 = band_tmp_.data();
    HistValue* t2 = band_tmp2_.data();
    std::vector<float>& acc = disp_;  // free until matching; reused as float accumulator
    band_fn(0, lo, t1);
    band_fn(hi, extent, t2);
    for (int i = 0; i < length; ++i) {
      acc[static_cast<std::size_t>(i)] = static_cast<float>(full[i] - t1[i] - t2[i]);
    }
    const bool sobel = config_.gradient == GradientKind::kSobel;
    const auto line_fn = [&](int line, HistValue* o) {  // one row (column): direct, no block overhead
      if (sobel) {
        band_fn(line, line + 1, o);
      } else if (x_axis) {
        row_gradient(img->data + static_cast<std::ptrdiff_t>(line) * img->stride, length, o);
      } else {
        const std::uint8_t* c = img->data + line;
        o[0] = 0;
        o[length - 1] = 0;
        for (int i = 1; i < length - 1; ++i) {
          o[i] = std::abs(static_cast<int>(c[(i + 1) * static_cast<std::ptrdiff_t>(img->stride)]) -
                          static_cast<int>(c[(i - 1) * static_cast<std::ptrdiff_t>(img->stride)]));
        }
      }
    };
    line_fn(line_in, t1);
    line_fn(line_out, t2);
    const float scale = 1.f / static_cast<float>(1 << hist_shift_);
    for (int i = 0; i < length; ++i) {
      const float v = acc[static_cast<std::size_t>(i)] + f * static_cast<float>(t1[i] - t2[i]);
      const float q = v * scale;
      cur_buf_[static_cast<std::size_t>(i)] = static_cast<HistValue>(q + (q >= 0.f ? 0.5f : -0.5f));  // round
    }
  }
  // Cross-axis compensation: content moved S > 0 along the other axis means the previous frame's
  // last S rows (columns) left the view and the current frame's first S entered; both are removed
  // so the compared histograms sum the same scene part.
  const int prev_set = 1 - strip_cur_;
  const int depth = x_axis ? std::min(strip_rows_depth_[prev_set], strip_rows_depth_[strip_cur_])
                          : std::min(strip_cols_depth_[prev_set], strip_cols_depth_[strip_cur_]);
  const float mag = std::abs(other_shift_px);
  if (!band && n == 1 && depth > 0 && std::isfinite(other_shift_px) && mag >= config_.cross_compensation_min_px) {
    const float k = std::min(mag, static_cast<float>(depth));
    const int k0 = static_cast<int>(k);
    const float f = k - static_cast<float>(k0);
    const int lead = x_axis ? 0 : 2;   // top / left
    const int trail = x_axis ? 1 : 3;  // bottom / right
    const int prev_side = other_shift_px > 0 ? trail : lead;
    const int cur_side = other_shift_px > 0 ? lead : trail;
    // Linear interpolation between the k0- and (k0+1)-deep strips for a fractional shift.
    const auto subtract = [&](HistValue* h, int set, int side) {
      const std::uint16_t* a = k0 >= 1 ? strip(set, side, k0) : nullptr;
      const std::uint16_t* b = k0 + 1 <= depth ? strip(set, side, k0 + 1) : a;
      const float fa = k0 >= 1 ? 1.f - f : 0.f;
      const float fb = b != nullptr ? f : 0.f;
      for (int i = 0; i < length; ++i) {
        const float va = a != nullptr ? static_cast<float>(a[i]) : 0.f;
        const float vb = b != nullptr ? static_cast<float>(b[i]) : 0.f;
        h[i] -= static_cast<HistValue>(fa * va + fb * vb + 0.5f);
      }
    };
    subtract(prev_buf_.data(), prev_set, prev_side);
    subtract(cur_buf_.data(), strip_cur_, cur_side);
  }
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
  const int matched =
      match_local(prev_buf_.data(), cur_buf_.data(), length, mp, disp_.data(), valid_.data(), contrast_.data());
  if (matched < 2) return out;
  LineFit fit = fit_line_trimmed(disp_.data(), valid_.data(), length);
  if (!fit.valid) return out;
  if (config_.refine_iterations > 0) {
    // Over n >= 2 frames the displacement error is divided by n: one step is enough there.
    fit = refine_line(prev_buf_.data(), cur_buf_.data(), length, valid_.data(), fit,
                      n >= 2 ? 1 : config_.refine_iterations);
  }

  const double contrast_sum = masked_sum4(contrast_.data(), valid_.data(), length);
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
  edge_histograms(left, config_.gradient, cur_x_.data(), cur_y_.data());
  narrow_hist(cur_x_.data(), width_, hist_shift_, ring_hist(true, head_));
  narrow_hist(cur_y_.data(), height_, hist_shift_, ring_hist(false, head_));
  ring_t_s_[static_cast<std::size_t>(head_)] = t_s;
  const bool rot_ok = std::isfinite(rotation_shift_px.x_px) && std::isfinite(rotation_shift_px.y_px);
  ring_rot_[static_cast<std::size_t>(head_)] = rot_ok ? rotation_shift_px : Shift{};
  ring_flow_[static_cast<std::size_t>(head_)] =
      Shift{std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::quiet_NaN()};
  store_band(left, true);
  store_band(left, false);
  // Edge strips of this frame serve cross-axis compensation, which only runs at horizon 1: now
  // (this frame as the later one) or at the next frame (as the earlier one). They are computed
  // only for an axis whose horizon is 1 now or will be 1 next frame (both follow from the flows
  // known at that point), and only while the other axis moves fast enough to need them.
  // Row strips serve hist_x (y motion), column strips hist_y.
  strip_cur_ = 1 - strip_cur_;
  strip_rows_depth_[strip_cur_] = 0;
  strip_cols_depth_[strip_cur_] = 0;
  const int n_x = frames_ > 1 ? horizon_for(true, frames_ - 1) : 1;
  const int n_y = frames_ > 1 ? horizon_for(false, frames_ - 1) : 1;
  if (strip_depth_ > 0 && (n_x == 1 || n_y == 1)) {
    compute_strips(left, strip_cur_, n_x == 1 ? strip_depth_for(prev_valid_y_, prev_flow_y_) : 0,
                   n_y == 1 ? strip_depth_for(prev_valid_x_, prev_flow_x_) : 0);
  }

  // Stereo needs no history.
  if (have_right) {
    edge_histogram_x(right, config_.gradient, right_x_.data());
    const StereoMatch m = match_stereo(cur_x_.data(), right_x_.data(), width_, stereo_params(config_));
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

  const auto run = [&](bool x_axis, float other_shift) {
    float total = 0.f;
    const int nb = band_horizon(x_axis, other_shift, total);
    if (nb >= 1) {
      AxisResult a = match_axis(x_axis, nb, total, true, &left);
      if (a.valid) return a;
    }
    const int n = x_axis ? n_x : n_y;
    AxisResult a = match_axis(x_axis, n, other_shift);
    // A long horizon can fail after a sudden acceleration: the previous frame is the fallback.
    if (!a.valid && n > 1) a = match_axis(x_axis, 1, other_shift);
    return a;
  };
  // x first with the y motion predicted from the previous frame, then y with this frame's x.
  AxisResult ax[2];
  ax[0] = run(true, prev_valid_y_ ? prev_flow_y_ : 0.f);
  ax[1] = run(false, ax[0].valid ? ax[0].flow_px : 0.f);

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

  // Strip depths follow the flows this frame STARTED with (measured: sizing them from this
  // frame's flows compensates more often after accelerations and raised take 1/3/4 MSE x ~5 %).
  const int rows_depth = strip_depth_for(prev_valid_y_, prev_flow_y_);
  const int cols_depth = strip_depth_for(prev_valid_x_, prev_flow_x_);
  prev_valid_x_ = ax[0].valid;
  prev_valid_y_ = ax[1].valid;
  prev_flow_x_ = ax[0].flow_px;
  prev_flow_y_ = ax[1].flow_px;
  ring_flow_[static_cast<std::size_t>(head_)] =
      Shift{ax[0].valid ? ax[0].flow_px : std::numeric_limits<float>::quiet_NaN(),
            ax[1].valid ? ax[1].flow_px : std::numeric_limits<float>::quiet_NaN()};

  // This frame's strips for the next comparison (horizon 1 next frame, not computed above).
  if (strip_depth_ > 0) {
    const int next_available = std::min(frames_ + 1, ring_capacity_) - 1;
    const int rows = strip_rows_depth_[strip_cur_] == 0 && horizon_for(true, next_available) == 1 ? rows_depth : 0;
    const int cols = strip_cols_depth_[strip_cur_] == 0 && horizon_for(false, next_available) == 1 ? cols_depth : 0;
    if (rows > 0 || cols > 0) {
      compute_strips(left, strip_cur_, rows > 0 ? rows : strip_rows_depth_[strip_cur_],
                     cols > 0 ? cols : strip_cols_depth_[strip_cur_]);
    }
  }
  return r;
}

}  // namespace edgeflight::edgeflow
