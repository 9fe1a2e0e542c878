#include "edgeflight/edgeflow/compensation.hpp"

#include <algorithm>
#include <cmath>

#include "edgeflight/edgeflow/histogram.hpp"
#include "kernels.hpp"

namespace edgeflight::edgeflow {

// ---- Strips (horizon 1) ----

void StripCompensation::allocate(Axis axis, int depth_max, int max_len, int shift) {
  axis_ = axis;
  depth_max_ = depth_max;
  max_len_ = max_len;
  shift_ = shift;
  strips_.assign(2 * 2 * static_cast<std::size_t>(depth_max) * static_cast<std::size_t>(max_len), 0);
  reset();
}

void StripCompensation::reset() {
  depth_[0] = depth_[1] = 0;
  cur_ = 0;
}

void StripCompensation::next_frame() {
  cur_ = 1 - cur_;
  depth_[cur_] = 0;
}

std::size_t StripCompensation::offset(int set, int side, int k) const {
  const std::size_t d = static_cast<std::size_t>(depth_max_);
  const std::size_t len = static_cast<std::size_t>(max_len_);
  return ((static_cast<std::size_t>(set) * 2 + static_cast<std::size_t>(side)) * d + static_cast<std::size_t>(k - 1)) *
         len;
}

// Deep enough for the shift predicted from the other axis's latest flow (margin for acceleration).
// None where band compensation takes over (clearly above its threshold).
int StripCompensation::depth_for(const AxisMotion& other, const Config& config) const {
  const float mag = std::abs(other.flow_px);
  if (!other.valid || !(mag >= 0.5f * config.cross_compensation_min_px)) return 0;
  if (config.band_compensation_fraction > 0.f && mag >= 1.25f * config.band_compensation_min_px) return 0;
  return std::min(depth_max_, static_cast<int>(std::ceil(1.5f * mag)) + 1);
}

void StripCompensation::compute(const ImageView& img, GradientKind kind, int depth) {
  depth_[cur_] = depth;
  if (depth <= 0) return;
  std::uint16_t* lead = strips_.data() + offset(cur_, 0, 1);
  std::uint16_t* trail = strips_.data() + offset(cur_, 1, 1);
  if (axis_ == Axis::kX) {
    edge_strips(img, kind, depth, shift_, lead, trail, max_len_, nullptr, nullptr, max_len_);
  } else {
    edge_strips(img, kind, depth, shift_, nullptr, nullptr, max_len_, lead, trail, max_len_);
  }
}

// Content moved S > 0 along the other axis: the previous frame's last S lines left the view and
// the current frame's first S entered (S < 0: the other way round).
void StripCompensation::apply(float other_shift_px, float min_shift_px, int length, HistValue* prev,
                              HistValue* cur) const {
  const int prev_set = 1 - cur_;
  const int depth = std::min(depth_[prev_set], depth_[cur_]);
  const float mag = std::abs(other_shift_px);
  if (depth <= 0 || !std::isfinite(other_shift_px) || !(mag >= min_shift_px)) return;
  const float k = std::min(mag, static_cast<float>(depth));
  const int k0 = static_cast<int>(k);
  const float f = k - static_cast<float>(k0);
  const int prev_side = other_shift_px > 0 ? 1 : 0;
  const int cur_side = other_shift_px > 0 ? 0 : 1;
  // Linear interpolation between the k0- and (k0+1)-deep strips for a fractional shift.
  const auto subtract = [&](HistValue* h, int set, int side) {
    const std::uint16_t* a = k0 >= 1 ? strips_.data() + offset(set, side, k0) : nullptr;
    const std::uint16_t* b = k0 + 1 <= depth ? strips_.data() + offset(set, side, k0 + 1) : a;
    const float fa = k0 >= 1 ? 1.f - f : 0.f;
    const float fb = b != nullptr ? f : 0.f;
    for (int i = 0; i < length; ++i) {
      const float va = a != nullptr ? static_cast<float>(a[i]) : 0.f;
      const float vb = b != nullptr ? static_cast<float>(b[i]) : 0.f;
      h[i] -= static_cast<HistValue>(fa * va + fb * vb + 0.5f);
    }
  };
  subtract(prev, prev_set, prev_side);
  subtract(cur, cur_, cur_side);
}

// ---- Bands (horizon >= 2) ----

namespace {

bool band_enabled(const Config& c) { return c.band_compensation_fraction > 0.f && c.adaptive_horizon; }

// The paper's horizon for this axis: ceil(1/|p|), or n_max when that exceeds it.
int own_horizon(float own_abs_px, int n_max) {
  return own_abs_px * static_cast<float>(n_max) > 1.f ? static_cast<int>(std::ceil(1.0f / own_abs_px)) : n_max;
}

}  // namespace

void BandCompensation::allocate(Axis axis, int capacity, int max_len, int shift) {
  axis_ = axis;
  max_len_ = max_len;
  shift_ = shift;
  const auto cap = static_cast<std::size_t>(capacity);
  hist_.assign(cap * static_cast<std::size_t>(max_len), 0);
  side_.assign(cap, 0);
  depth_.assign(cap, 0);
}

void BandCompensation::reset() { std::fill(side_.begin(), side_.end(), std::int8_t{0}); }

void BandCompensation::store(int slot, const ImageView& img, const Config& config, const AxisMotion& own,
                             const AxisMotion& other, int length, int extent, HistValue* tmp) {
  const auto k = static_cast<std::size_t>(slot);
  side_[k] = 0;
  if (!band_enabled(config)) return;
  const float own_abs = std::abs(own.flow_px);
  if (!own.valid || !other.valid || !std::isfinite(own_abs) ||
      !(std::abs(other.flow_px) >= config.band_compensation_min_px)) {
    return;
  }
  const int max_depth =
      std::min(255, static_cast<int>(config.band_compensation_fraction * static_cast<float>(extent)));
  const int n_own = own_horizon(own_abs, config.horizon_max);
  const int depth =
      std::min(max_depth, static_cast<int>(std::ceil(1.25f * std::abs(other.flow_px) * static_cast<float>(n_own))) + 2);
  if (depth < 2) return;
  // Content moving toward +other: the last lines leave the view.
  const int side = other.flow_px > 0.f ? 1 : -1;
  const int b0 = side > 0 ? extent - depth : 0;
  edge_band(img, config.gradient, axis_, b0, b0 + depth, tmp);
  detail::narrow_hist(tmp, length, shift_, hist_.data() + k * static_cast<std::size_t>(max_len_));
  side_[k] = static_cast<std::int8_t>(side);
  depth_[k] = static_cast<std::uint8_t>(depth);
}

int BandCompensation::horizon(const Config& config, const AxisMotion& own, float other_now_px,
                              const float* other_flow_px, const RingIndex& ring, int available,
                              float& total_shift_px) const {
  if (!band_enabled(config)) return 0;
  const float own_abs = std::abs(own.flow_px);
  if (!own.valid || !std::isfinite(own_abs) || !std::isfinite(other_now_px)) return 0;
  const int n_own = own_horizon(own_abs, std::min(config.horizon_max, available));
  float s = other_now_px;
  int best = 0;
  for (int n = 1; n <= n_own; ++n) {
    if (n >= 2) {
      const float fo = other_flow_px[ring.back(n - 1)];
      if (!std::isfinite(fo)) break;
      s += fo;
    }
    const auto k = static_cast<std::size_t>(ring.back(n));
    const int side = side_[k];
    if (side == 0 || (s > 0.f) != (side > 0) || !(std::abs(s) + 1.f <= static_cast<float>(depth_[k]))) continue;
    best = n;
    total_shift_px = s;
  }
  return best;
}

// Earlier frame: its histogram without its band (lines [0, E-M) for S > 0, [M, E) for S < 0).
// Current frame: the same scene lines, shifted by S = k + f: linear interpolation between the
// line ranges shifted by k and k + 1, each = full - (lines before) - (lines after).
void BandCompensation::apply(int slot, float other_shift_px, const ImageView& img, GradientKind kind,
                             const HistValue* full, int length, int extent, HistValue* prev, HistValue* cur,
                             const BandScratch& scratch) const {
  const auto key = static_cast<std::size_t>(slot);
  const int depth = depth_[key];
  const std::uint16_t* band = hist_.data() + key * static_cast<std::size_t>(max_len_);
  for (int i = 0; i < length; ++i) prev[i] -= band[i];
  const float a = std::abs(other_shift_px);
  const int k = static_cast<int>(a);
  const float f = a - static_cast<float>(k);
  // Lines of the current frame kept for shift k: [k, k + E - M) (S > 0) or [M - k, E - k) (S < 0);
  // for shift k + 1 one line moves in at one end and one out at the other.
  const int lo = other_shift_px > 0.f ? k : depth - k;
  const int hi = lo + extent - depth;
  const int line_in = other_shift_px > 0.f ? hi : lo - 1;   // joins at shift k + 1
  const int line_out = other_shift_px > 0.f ? lo : hi - 1;  // leaves at shift k + 1
  HistValue* t1 = scratch.lines_a;
  HistValue* t2 = scratch.lines_b;
  float* sum = scratch.sum;
  edge_band(img, kind, axis_, 0, lo, t1);
  edge_band(img, kind, axis_, hi, extent, t2);
  for (int i = 0; i < length; ++i) sum[i] = static_cast<float>(full[i] - t1[i] - t2[i]);
  edge_band(img, kind, axis_, line_in, line_in + 1, t1);
  edge_band(img, kind, axis_, line_out, line_out + 1, t2);
  const float scale = 1.f / static_cast<float>(1 << shift_);
  for (int i = 0; i < length; ++i) {
    const float v = sum[i] + f * static_cast<float>(t1[i] - t2[i]);
    const float q = v * scale;
    cur[i] = static_cast<HistValue>(q + (q >= 0.f ? 0.5f : -0.5f));  // round
  }
}

}  // namespace edgeflight::edgeflow
