#include "edgeflight/edgeflow/edgeflow.hpp"

#include <algorithm>
#include <cmath>

#include "edgeflight/edgeflow/histogram.hpp"
#include "edgeflight/edgeflow/horizon.hpp"
#include "edgeflight/edgeflow/line_fit.hpp"
#include "edgeflight/edgeflow/matching.hpp"
#include "edgeflight/edgeflow/quality.hpp"
#include "edgeflight/edgeflow/refine.hpp"
#include "edgeflight/edgeflow/stereo.hpp"
#include "kernels.hpp"

namespace edgeflight::edgeflow {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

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

EdgeFlow::EdgeFlow(const Config& config) : config_(config), height_filter_(config.height_filter) {
  config_.validate();
  ring_capacity_ = config_.horizon_max + 1;
  // Largest possible bin: every summed pixel at the maximal gradient.
  const std::int64_t max_bin = static_cast<std::int64_t>(std::max(config_.max_width, config_.max_height)) * 255 *
                               gradient_gain(config_.gradient);
  hist_shift_ = 0;
  while ((max_bin >> hist_shift_) > 65535) ++hist_shift_;
  allocate_axis(axes_[0], Axis::kX, config_.max_width);
  allocate_axis(axes_[1], Axis::kY, config_.max_height);
  ring_t_s_.assign(static_cast<std::size_t>(ring_capacity_), 0.0);
  const auto longest = static_cast<std::size_t>(std::max(config_.max_width, config_.max_height));
  right_x_.assign(static_cast<std::size_t>(config_.max_width), 0);
  prev_buf_.assign(longest, 0);
  cur_buf_.assign(longest, 0);
  disp_.assign(longest, 0.f);
  valid_.assign(longest, 0);
  contrast_.assign(longest, 0.f);
  band_tmp_.assign(longest, 0);
  band_tmp2_.assign(longest, 0);
  reset();
}

void EdgeFlow::allocate_axis(AxisState& a, Axis axis, int max_len) {
  const auto cap = static_cast<std::size_t>(ring_capacity_);
  a.axis = axis;
  a.max_len = max_len;
  a.ring.assign(cap * static_cast<std::size_t>(max_len), 0);
  a.rot_px.assign(cap, 0.f);
  a.flow_px.assign(cap, 0.f);
  a.band.allocate(axis, ring_capacity_, max_len, hist_shift_);
  a.strips.allocate(axis, config_.cross_compensation_px, max_len, hist_shift_);
  a.cur.assign(static_cast<std::size_t>(max_len), 0);
}

void EdgeFlow::reset() {
  frames_ = 0;
  head_ = 0;
  for (AxisState& a : axes_) {
    a.length = 0;
    a.prev = AxisMotion{};
    a.strips.reset();
    a.band.reset();
  }
  height_filter_.reset();
}

double EdgeFlow::focal_x_px(int width_px) const {
  return focal_length_px(width_px > 0 ? width_px : config_.max_width, config_.fov_x_rad);
}

std::size_t EdgeFlow::state_bytes() const {
  std::size_t bytes = ring_t_s_.size() * sizeof(double) + 2 * sizeof(int);  // stamps, frames_, head_
  for (const AxisState& a : axes_) {
    bytes += a.ring.size() * sizeof(std::uint16_t) + (a.rot_px.size() + a.flow_px.size()) * sizeof(float) +
             a.band.state_bytes() + a.strips.set_bytes() + 3 * sizeof(int) /* strip depths, set index */ +
             sizeof(AxisMotion);
  }
  return bytes;
}

std::size_t EdgeFlow::scratch_bytes() const {
  std::size_t bytes = (right_x_.size() + prev_buf_.size() + cur_buf_.size() + band_tmp_.size() + band_tmp2_.size()) *
                          sizeof(HistValue) +
                      (disp_.size() + contrast_.size()) * sizeof(float) + valid_.size();
  for (const AxisState& a : axes_) bytes += a.strips.set_bytes() + a.cur.size() * sizeof(HistValue);
  return bytes;
}

int EdgeFlow::horizon_for(const AxisState& a, int available) const {
  if (!config_.adaptive_horizon) return 1;
  const AxisState& b = other(a);
  HorizonInput hi;
  hi.own_valid = a.prev.valid;
  hi.own_flow_px = a.prev.flow_px;
  hi.other_valid = b.prev.valid;
  hi.other_flow_px = b.prev.flow_px;
  hi.other_extent_px = b.length;
  hi.cross_axis_fraction = config_.cross_axis_fraction;
  hi.horizon_max = config_.horizon_max;
  hi.available = available;
  return choose_horizon(hi);
}

FlowResult EdgeFlow::update(const ImageView& left, const ImageView& right, const Shift& rotation_shift_px,
                            double t_s) {
  FlowResult r;
  const bool have_right = config_.stereo && right.data != nullptr;
  r.status = check_input(left, right, t_s, have_right);
  if (r.status != Status::kOk && r.status != Status::kSizeChanged) return r;
  const bool size_changed = r.status == Status::kSizeChanged;

  store_frame(left, rotation_shift_px, t_s);
  const int n_x = frames_ > 1 ? horizon_for(axes_[0], frames_ - 1) : 1;
  const int n_y = frames_ > 1 ? horizon_for(axes_[1], frames_ - 1) : 1;
  prepare_strips(left, n_x, n_y);
  if (have_right) measure_height(right, t_s, r);  // stereo needs no history

  if (frames_ == 1) {
    r.status = size_changed ? Status::kSizeChanged : Status::kFirstFrame;
    return r;
  }
  // x first with the y motion predicted from the previous frame, then y with this frame's x.
  const AxisMotion& prev_y = axes_[1].prev;
  const AxisResult x = measure_axis(axes_[0], n_x, prev_y.valid ? prev_y.flow_px : 0.f, left);
  const AxisResult y = measure_axis(axes_[1], n_y, x.valid ? x.flow_px : 0.f, left);
  fill_flow(x, y, t_s, r);
  finish_frame(left, x, y);
  return r;
}

// kOk, or why the frame is not processed; kSizeChanged: the state was reset, go on as a first frame.
Status EdgeFlow::check_input(const ImageView& left, const ImageView& right, double t_s, bool have_right) {
  if (left.data == nullptr) return Status::kNullImage;
  const int need = min_histogram_length(config_);
  if (left.width < need || left.height < need || left.width > config_.max_width ||
      left.height > config_.max_height || left.stride < left.width) {
    return Status::kBadSize;
  }
  if (have_right && (right.width != left.width || right.height != left.height || right.stride < right.width)) {
    return Status::kBadSize;
  }
  if (!std::isfinite(t_s)) return Status::kBadStamp;
  bool size_changed = false;
  if (frames_ > 0 && (left.width != axes_[0].length || left.height != axes_[1].length)) {
    reset();
    size_changed = true;
  }
  if (frames_ > 0 && !(t_s > ring_t_s_[static_cast<std::size_t>(head_)])) return Status::kBadStamp;
  return size_changed ? Status::kSizeChanged : Status::kOk;
}

// The new frame's histograms, stamp and rotation into the ring; its bands for later long horizons.
void EdgeFlow::store_frame(const ImageView& left, const Shift& rotation_shift_px, double t_s) {
  head_ = frames_ == 0 ? 0 : (head_ + 1) % ring_capacity_;
  frames_ = std::min(frames_ + 1, ring_capacity_);
  axes_[0].length = left.width;
  axes_[1].length = left.height;
  edge_histograms(left, config_.gradient, axes_[0].cur.data(), axes_[1].cur.data());
  const bool rot_ok = std::isfinite(rotation_shift_px.x_px) && std::isfinite(rotation_shift_px.y_px);
  const auto slot = static_cast<std::size_t>(head_);
  for (AxisState& a : axes_) {
    detail::narrow_hist(a.cur.data(), a.length, hist_shift_, ring_hist(a, head_));
    a.rot_px[slot] = !rot_ok ? 0.f : (a.axis == Axis::kX ? rotation_shift_px.x_px : rotation_shift_px.y_px);
    a.flow_px[slot] = kNaN;
  }
  ring_t_s_[slot] = t_s;
  for (AxisState& a : axes_) {
    a.band.store(head_, left, config_, a.prev, other(a).prev, a.length, other(a).length, band_tmp_.data());
  }
}

// Edge strips of this frame serve strip compensation, which only runs at horizon 1: now (this
// frame as the later one) or at the next frame (as the earlier one). They are computed here only
// for an axis whose horizon is 1 now (finish_frame adds those needed next frame), and only while
// the other axis moves fast enough to need them.
void EdgeFlow::prepare_strips(const ImageView& left, int n_x, int n_y) {
  for (AxisState& a : axes_) a.strips.next_frame();
  if (config_.cross_compensation_px <= 0 || (n_x != 1 && n_y != 1)) return;
  const int n[2] = {n_x, n_y};
  for (AxisState& a : axes_) {
    if (n[a.axis == Axis::kX ? 0 : 1] == 1) {
      a.strips.compute(left, config_.gradient, a.strips.depth_for(other(a).prev, config_));
    }
  }
}

void EdgeFlow::measure_height(const ImageView& right, double t_s, FlowResult& r) {
  const int width = axes_[0].length;
  edge_histogram_x(right, config_.gradient, right_x_.data());
  const StereoMatch m = match_stereo(axes_[0].cur.data(), right_x_.data(), width, stereo_params(config_));
  const double focal_px = focal_x_px(width);
  const double bf = config_.baseline_m * focal_px;
  bool matched = false;
  double d = 0.0;
  if (m.valid) {
    r.raw_disparity_px = m.raw_disparity_px;
    d = m.raw_disparity_px - config_.disparity_offset_px;
    r.disparity_px = static_cast<float>(d);
    if (d >= config_.min_disparity_px) {
      r.raw_height_m = static_cast<float>(height_from_disparity(d, config_.baseline_m, focal_px));
      matched = std::isfinite(r.raw_height_m);
      r.quality_stereo = matched ? m.contrast : 0.f;
    }
  }
  if (!config_.height_filter.enabled) {
    r.height_valid = matched;
    r.height_measured = matched;
    r.height_m = matched ? r.raw_height_m : kNaN;
    return;
  }
  const HeightEstimate e = height_filter_.update(t_s, matched, d, bf);
  if (!height_filter_.initialised()) return;  // height_m stays NaN until the first measurement
  r.height_m = static_cast<float>(e.height_m);
  r.height_std_m = static_cast<float>(e.height_std_m);
  r.height_valid = e.valid;
  r.height_measured = e.measured;
}

// Band-compensated long horizon first; else the paper's horizon n_paper; a long horizon can fail
// after a sudden acceleration, then the previous frame is the fallback.
EdgeFlow::AxisResult EdgeFlow::measure_axis(AxisState& a, int n_paper, float other_shift_px,
                                            const ImageView& left) {
  float total = 0.f;
  const int nb = a.band.horizon(config_, a.prev, other_shift_px, other(a).flow_px.data(), ring(), frames_ - 1, total);
  if (nb >= 1) {
    const AxisResult res = match_axis(a, nb, total, true, left);
    if (res.valid) return res;
  }
  AxisResult res = match_axis(a, n_paper, other_shift_px, false, left);
  if (!res.valid && n_paper > 1) res = match_axis(a, 1, other_shift_px, false, left);
  return res;
}

void EdgeFlow::fill_flow(const AxisResult& x, const AxisResult& y, double t_s, FlowResult& r) const {
  r.flow_x_valid = x.valid;
  r.flow_y_valid = y.valid;
  r.flow_x_px = x.flow_px;
  r.flow_y_px = y.flow_px;
  r.div_x = x.div;
  r.div_y = y.div;
  r.quality_x = x.quality;
  r.quality_y = y.quality;
  r.horizon_x = x.horizon;
  r.horizon_y = y.horizon;
  r.search_offset_x_px = x.offset_px;
  r.search_offset_y_px = y.offset_px;
  r.valid_positions_x = x.positions;
  r.valid_positions_y = y.positions;
  r.dt_x_s = x.dt_s;
  r.dt_y_s = y.dt_s;
  const int n_long = std::max(x.horizon, y.horizon);
  r.dt_s = (t_s - ring_t_s_[static_cast<std::size_t>(slot_back(n_long))]) / n_long;
  r.valid = x.valid && y.valid;
  r.status = (x.valid || y.valid) ? Status::kOk : Status::kNoFlow;
}

// This frame's flows become the latest; strips this frame needs as the earlier one next frame.
void EdgeFlow::finish_frame(const ImageView& left, const AxisResult& x, const AxisResult& y) {
  // Strip depths follow the flows this frame STARTED with (measured: sizing them from this
  // frame's flows compensates more often after accelerations and raised take 1/3/4 MSE x ~5 %).
  int depth[2] = {0, 0};
  for (const AxisState& a : axes_) depth[a.axis == Axis::kX ? 0 : 1] = a.strips.depth_for(other(a).prev, config_);
  const AxisResult* res[2] = {&x, &y};
  for (int i = 0; i < 2; ++i) {
    axes_[i].prev = AxisMotion{res[i]->valid, res[i]->flow_px};
    axes_[i].flow_px[static_cast<std::size_t>(head_)] = res[i]->valid ? res[i]->flow_px : kNaN;
  }
  if (config_.cross_compensation_px <= 0) return;
  const int next_available = std::min(frames_ + 1, ring_capacity_) - 1;
  for (int i = 0; i < 2; ++i) {
    AxisState& a = axes_[i];
    if (!a.strips.computed() && horizon_for(a, next_available) == 1 && depth[i] > 0) {
      a.strips.compute(left, config_.gradient, depth[i]);
    }
  }
}

EdgeFlow::AxisResult EdgeFlow::match_axis(AxisState& a, int n, float other_shift_px, bool band,
                                          const ImageView& img) {
  const std::int32_t hist_sum = detail::widen_pair(ring_hist(a, slot_back(n)), ring_hist(a, slot_back(0)),
                                                   a.cur.data(), a.length, prev_buf_.data(), cur_buf_.data());
  compensate(a, n, other_shift_px, band, img);
  const float offset = search_offset(a, n);
  MatchParams mp;
  mp.half_window = config_.half_window;
  mp.search = config_.search;
  mp.centre = std::isfinite(offset) ? static_cast<int>(std::lround(std::clamp(offset, -1e4f, 1e4f))) : 0;
  mp.subpixel = config_.subpixel;
  mp.method = config_.subpixel_method;
  const int matched =
      match_local(prev_buf_.data(), cur_buf_.data(), a.length, mp, disp_.data(), valid_.data(), contrast_.data());
  return fit_axis(a, n, hist_sum, offset, matched);
}

// The compared histograms over the same scene part: band (long horizon) or strips (n = 1).
void EdgeFlow::compensate(AxisState& a, int n, float other_shift_px, bool band, const ImageView& img) {
  if (band) {
    // disp_ is free until matching: the band's float accumulator.
    const BandScratch scratch{band_tmp_.data(), band_tmp2_.data(), disp_.data()};
    a.band.apply(slot_back(n), other_shift_px, img, config_.gradient, a.cur.data(), a.length, other(a).length,
                 prev_buf_.data(), cur_buf_.data(), scratch);
  } else if (n == 1) {
    a.strips.apply(other_shift_px, config_.cross_compensation_min_px, a.length, prev_buf_.data(), cur_buf_.data());
  }
}

float EdgeFlow::search_offset(const AxisState& a, int n) const {
  float offset = 0.f;
  for (int k = 0; k < n; ++k) offset += a.rot_px[static_cast<std::size_t>(slot_back(k))];
  return offset;
}

EdgeFlow::AxisResult EdgeFlow::fit_axis(const AxisState& a, int n, std::int32_t hist_sum, float offset_px,
                                        int matched) {
  AxisResult out;
  out.horizon = n;
  out.offset_px = offset_px;
  if (matched < 2) return out;
  LineFit fit = config_.fit == LineFitKind::kTrimmed
                    ? fit_line_trimmed(disp_.data(), valid_.data(), a.length)  // clears the trimmed positions
                    : fit_line(disp_.data(), valid_.data(), a.length);
  if (!fit.valid) return out;
  if (config_.refine_iterations > 0) {
    // Over n >= 2 frames the displacement error is divided by n: one step is enough there.
    fit = refine_line(prev_buf_.data(), cur_buf_.data(), a.length, valid_.data(), fit,
                      n >= 2 ? 1 : config_.refine_iterations);
  }
  const double contrast_sum = detail::masked_sum4(contrast_.data(), valid_.data(), a.length);
  const int summed = summed_rows(config_.gradient, other(a).length);
  QualityInput q;
  q.contrast = static_cast<float>(contrast_sum / fit.count);
  q.texture_per_px = static_cast<float>(static_cast<double>(hist_sum) /
                                        (static_cast<double>(a.length - 2) * summed * gradient_gain(config_.gradient)));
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

}  // namespace edgeflight::edgeflow
