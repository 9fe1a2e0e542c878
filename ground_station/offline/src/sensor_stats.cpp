#include "edgeflight/offline/sensor_stats.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <numeric>
#include <stdexcept>

namespace edgeflight::offline {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Std of a unit Gaussian clipped at +-3 sigma: the clipped estimate is divided by it.
constexpr double kClip3Std = 0.986577;

double median_of(std::vector<double> v) {
  if (v.empty()) return NAN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

double std_of(const std::vector<double>& v) {
  if (v.size() < 2) return NAN;
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double s = 0.0;
  for (double x : v) s += (x - mean) * (x - mean);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// Median of integer differences in [-255, 255] from their histogram.
int histogram_median(const std::array<int, 511>& hist, int count) {
  int acc = 0;
  for (int i = 0; i < 511; ++i) {
    acc += hist[static_cast<std::size_t>(i)];
    if (2 * acc >= count) return i - 255;
  }
  return 0;
}

// Offset of the content of `cur` against `prev` (cur(x) = prev(x - d)) by a 2-D SAD over
// +-r px on every second pixel of the shared interior, refined per axis to sub-pixel. NaN when
// the minimum sits on the search border (the motion is beyond the search, or no texture).
void image_shift(const std::uint8_t* prev, const std::uint8_t* cur, int w, int h, int r, double& dx, double& dy) {
  dx = dy = NAN;
  const int m = r + 2;
  if (w <= 2 * m + 8 || h <= 2 * m + 8) return;
  const int side = 2 * r + 1;
  std::vector<double> cost(static_cast<std::size_t>(side * side));
  for (int sy = -r; sy <= r; ++sy) {
    for (int sx = -r; sx <= r; ++sx) {
      long acc = 0;
      for (int y = m; y < h - m; y += 2) {
        const std::uint8_t* p = prev + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
        const std::uint8_t* q = cur + static_cast<std::size_t>(y + sy) * static_cast<std::size_t>(w) + sx;
        for (int x = m; x < w - m; x += 2) acc += std::abs(int(q[x]) - int(p[x]));
      }
      cost[static_cast<std::size_t>((sy + r) * side + sx + r)] = static_cast<double>(acc);
    }
  }
  const auto best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  const int iy = best / side, ix = best % side;
  if (ix == 0 || iy == 0 || ix == side - 1 || iy == side - 1) return;
  auto at = [&](int yy, int xx) { return cost[static_cast<std::size_t>(yy * side + xx)]; };
  // Equiangular (V) fit: a SAD cost is V-shaped about its minimum, where a parabola's vertex
  // is biased toward the nearest whole pixel.
  auto vertex = [](double c0, double c1, double c2) {
    const double rise = std::max(c0, c2) - c1;
    return rise > 0.0 ? 0.5 * (c0 - c2) / rise : 0.0;
  };
  dx = ix - r + vertex(at(iy, ix - 1), at(iy, ix), at(iy, ix + 1));
  dy = iy - r + vertex(at(iy - 1, ix), at(iy, ix), at(iy + 1, ix));
}

}  // namespace

SensorStatsAccumulator::SensorStatsAccumulator(int width, int height, SensorStatsOptions options)
    : width_(width), height_(height), opt_(options) {
  if (width < 8 || height < 8) throw std::invalid_argument("sensor stats: image smaller than 8x8");
  n_ = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  sum_image_.assign(2 * n_, 0.0);
  prev_.assign(2 * n_, 0);
  diff_.resize(2 * n_);
}

void SensorStatsAccumulator::add_noise_pair(const std::uint8_t* cur, const std::uint8_t* prev) {
  // Only pixels flat in the previous frame: at rest the board still moves a fraction of a pixel
  // (hand-held, OptiTrack noise), which on an edge changes the value by far more than the noise.
  // The flatness test leaves the pixel itself out, so it does not select on its own noise.
  const int cams = stereo_ ? 2 : 1;
  std::size_t n = 0;
  std::array<int, 511> hist{};
  for (int c = 0; c < cams; ++c) {
    const std::uint8_t* p = prev + static_cast<std::size_t>(c) * n_;
    const std::uint8_t* q = cur + static_cast<std::size_t>(c) * n_;
    for (int y = 1; y + 1 < height_; ++y) {
      for (int x = 1; x + 1 < width_; ++x) {
        const std::size_t i = static_cast<std::size_t>(y * width_ + x);
        const int gx = std::abs(int(p[i + 1]) - int(p[i - 1]));
        const int gy = std::abs(int(p[i + static_cast<std::size_t>(width_)]) - int(p[i - static_cast<std::size_t>(width_)]));
        if (gx + gy > opt_.flat_gradient_dn) continue;
        diff_[n] = int(q[i]) - int(p[i]);
        ++hist[static_cast<std::size_t>(diff_[n] + 255)];
        ++n;
      }
    }
  }
  if (n < 200) return;
  const int med = histogram_median(hist, static_cast<int>(n));
  std::array<int, 256> abs_hist{};
  for (std::size_t i = 0; i < n; ++i) ++abs_hist[static_cast<std::size_t>(std::min(255, std::abs(diff_[i] - med)))];
  int acc = 0, mad = 0;
  for (int i = 0; i < 256; ++i) {
    acc += abs_hist[static_cast<std::size_t>(i)];
    if (2 * acc >= static_cast<int>(n)) {
      mad = i;
      break;
    }
  }
  double sigma = std::max(1.4826 * mad, 0.5);
  double sum_sq = 0.0;
  for (int iter = 0; iter < 5; ++iter) {
    const double lim = 3.0 * sigma;
    sum_sq = 0.0;
    double cnt = 0.0;
    for (int a = 0; a < 256 && a <= lim; ++a) {
      sum_sq += double(a) * a * abs_hist[static_cast<std::size_t>(a)];
      cnt += abs_hist[static_cast<std::size_t>(a)];
    }
    if (cnt < 2.0) return;
    sigma = std::sqrt(sum_sq / cnt) / kClip3Std;
  }
  // sigma is the std of a difference of two frames: each frame's noise is sigma / sqrt(2).
  noise_sum_sq_ += 0.5 * sigma * sigma;
  noise_count_ += 1.0;
  ++noise_pairs_;
}

void SensorStatsAccumulator::add(double t_s, const std::uint8_t* left, const std::uint8_t* right, bool static_frame,
                                 bool usable) {
  if (left == nullptr) throw std::invalid_argument("sensor stats: null image");
  if (stamps_.empty()) stereo_ = right != nullptr;
  const std::size_t n = stereo_ ? 2 * n_ : n_;
  // Left then right in one buffer: the figures pool both cameras.
  std::vector<std::uint8_t> cur(n);
  std::copy(left, left + n_, cur.begin());
  if (stereo_) std::copy(right, right + n_, cur.begin() + static_cast<std::ptrdiff_t>(n_));

  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += cur[i];
  const double mean = sum / static_cast<double>(n);

  bool repeated = false;
  double shift_x = NAN, shift_y = NAN;
  int stale_rows = 0;
  if (have_prev_) {
    for (int y = 0; y < height_; ++y) {
      const std::size_t r = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
      stale_rows += std::equal(cur.begin() + static_cast<std::ptrdiff_t>(r), cur.begin() + static_cast<std::ptrdiff_t>(r) + width_,
                               prev_.begin() + static_cast<std::ptrdiff_t>(r))
                        ? 1
                        : 0;
    }
    if (stale_rows == height_) stale_rows = 0;  // a whole repeat, counted as such
    double abs_sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) abs_sum += std::abs(int(cur[i]) - int(prev_[i]));
    repeated = abs_sum / static_cast<double>(n) <= opt_.near_repeat_mean_abs_dn;
    const bool prev_static = !static_.empty() && static_.back() && usable_.back() && !repeated_.back();
    if (static_frame && usable && prev_static && !repeated) add_noise_pair(cur.data(), prev_.data());
    if (usable && usable_.back() && !repeated) image_shift(prev_.data(), cur.data(), width_, height_, opt_.shift_search_px, shift_x, shift_y);
  }
  double split = NAN;
  const double len2 = shift_x * shift_x + shift_y * shift_y;
  if (std::isfinite(len2) && len2 >= opt_.capture_min_shift_px * opt_.capture_min_shift_px) {
    const int half = height_ / 2;
    const std::size_t off = static_cast<std::size_t>(half) * static_cast<std::size_t>(width_);
    double tx = NAN, ty = NAN, bx = NAN, by = NAN;
    image_shift(prev_.data(), cur.data(), width_, half, opt_.shift_search_px, tx, ty);
    image_shift(prev_.data() + off, cur.data() + off, width_, height_ - half, opt_.shift_search_px, bx, by);
    if (std::isfinite(tx + ty + bx + by)) split = ((bx - tx) * shift_x + (by - ty) * shift_y) / len2;
  }
  row_split_.push_back(split);
  shift_x_.push_back(shift_x);
  shift_y_.push_back(shift_y);

  // Texture: mean |I(x+1) - I(x-1)| per column, per camera.
  const int cams = stereo_ ? 2 : 1;
  double tex_sum = 0.0;
  for (int c = 0; c < cams; ++c) {
    const std::uint8_t* img = cur.data() + static_cast<std::size_t>(c) * n_;
    for (int x = 0; x < width_; ++x) {
      double col = 0.0;
      if (x > 0 && x + 1 < width_) {
        for (int y = 0; y < height_; ++y) {
          const std::size_t r = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
          col += std::abs(int(img[r + static_cast<std::size_t>(x) + 1]) - int(img[r + static_cast<std::size_t>(x) - 1]));
        }
        col /= height_;
        column_energy_.push_back(col);
        tex_sum += col;
      }
    }
  }
  texture_.push_back(tex_sum / (cams * (width_ - 2)));

  // Sharpness per axis over the interior (forward differences: what a blur lowers first).
  const int b = std::min(opt_.sharpness_border_px, std::min(width_, height_) / 4);
  double ex = 0.0, ey = 0.0, cnt = 0.0;
  for (int c = 0; c < cams; ++c) {
    const std::uint8_t* img = cur.data() + static_cast<std::size_t>(c) * n_;
    for (int y = b; y + 1 < height_ - b; ++y) {
      const std::uint8_t* row = img + static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
      const std::uint8_t* below = row + width_;
      for (int x = b; x + 1 < width_ - b; ++x) {
        ex += std::abs(int(row[x + 1]) - int(row[x]));
        ey += std::abs(int(below[x]) - int(row[x]));
        cnt += 1.0;
      }
    }
  }
  energy_x_.push_back(cnt > 0.0 ? ex / cnt : NAN);
  energy_y_.push_back(cnt > 0.0 ? ey / cnt : NAN);

  if (usable && !repeated) {
    for (std::size_t i = 0; i < n; ++i) sum_image_[i] += cur[i];
    ++sum_images_;
  }
  stamps_.push_back(t_s);
  interval_stamps_.push_back(t_s);
  means_.push_back(mean);
  usable_.push_back(usable ? 1 : 0);
  static_.push_back(static_frame ? 1 : 0);
  repeated_.push_back(repeated ? 1 : 0);
  stale_rows_.push_back(stale_rows);
  prev_.assign(cur.begin(), cur.end());
  prev_.resize(2 * n_);
  have_prev_ = true;
}

SensorStats SensorStatsAccumulator::finish() const {
  SensorStats s;
  s.frames = static_cast<int>(stamps_.size());
  s.noise_pairs = noise_pairs_;
  s.noise_std_dn = noise_count_ > 0 ? std::sqrt(noise_sum_sq_ / noise_count_) : NAN;
  for (std::uint8_t f : static_) s.static_frames += f;
  if (s.frames == 0) return s;
  s.mean_dn = std::accumulate(means_.begin(), means_.end(), 0.0) / s.frames;

  // Stamps.
  std::vector<double> iv;
  for (std::size_t k = 1; k < interval_stamps_.size(); ++k) iv.push_back(interval_stamps_[k] - interval_stamps_[k - 1]);
  s.intervals = static_cast<int>(iv.size());
  std::vector<double> positive;
  for (double d : iv) if (d > 0.0) positive.push_back(d);
  s.median_interval_s = median_of(positive);
  std::vector<double> jitter;
  for (double d : iv) {
    if (d > 1.5 * s.median_interval_s) s.dropped += static_cast<int>(std::lround(d / s.median_interval_s)) - 1;
    else if (d >= 0.5 * s.median_interval_s) jitter.push_back(d - s.median_interval_s);
    // A burst (a frame saved right after its predecessor) is a logging event, counted on its
    // own; as a deviation of most of a period it would dominate the jitter.
    if (d > 0.0 && d < 0.5 * s.median_interval_s) ++s.bursts;
  }
  double j2 = 0.0;
  for (double d : jitter) j2 += d * d;
  s.jitter_std_s = jitter.empty() ? NAN : std::sqrt(j2 / static_cast<double>(jitter.size()));
  capture_jitter(s);
  for (std::uint8_t r : repeated_) s.repeated += r;
  if (s.intervals > 0) {
    s.dropped_rate = double(s.dropped) / (s.intervals + s.dropped);
    s.repeated_rate = double(s.repeated) / s.intervals;
  }

  // Mean-intensity changes.
  std::vector<double> rel, rel_static;
  for (std::size_t k = 1; k < means_.size(); ++k) {
    if (!usable_[k] || !usable_[k - 1] || repeated_[k] || !(means_[k - 1] > 0.0)) continue;
    const double r = (means_[k] - means_[k - 1]) / means_[k - 1];
    rel.push_back(r);
    if (static_[k] && static_[k - 1]) rel_static.push_back(r);
  }
  s.mean_rel_change_std = std_of(rel);
  s.static_mean_rel_change_std = std_of(rel_static);

  // Flicker: amplitude spectrum (irregular stamps: a direct Fourier sum) of the relative mean
  // over a centred 9-frame moving average, which removes the slow changes of the scene.
  std::vector<double> t, x;
  for (std::size_t k = 0; k < means_.size(); ++k) {
    if (!usable_[k] || repeated_[k]) continue;
    t.push_back(stamps_[k]);
    x.push_back(means_[k]);
  }
  if (x.size() >= 32 && s.median_interval_s > 0.0) {
    std::vector<double> hp(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      const std::size_t a = k >= 4 ? k - 4 : 0, b = std::min(x.size() - 1, k + 4);
      double m = 0.0;
      for (std::size_t j = a; j <= b; ++j) m += x[j];
      m /= static_cast<double>(b - a + 1);
      hp[k] = m > 0.0 ? x[k] / m - 1.0 : 0.0;
    }
    const double nyquist = 0.5 / s.median_interval_s;
    std::vector<double> amps;
    double best = -1.0, best_f = 0.0;
    for (double f = opt_.flicker_min_hz; f <= nyquist; f += 0.01) {
      std::complex<double> acc{0.0, 0.0};
      for (std::size_t k = 0; k < hp.size(); ++k) acc += hp[k] * std::polar(1.0, -2.0 * kPi * f * t[k]);
      const double a = 2.0 * std::abs(acc) / static_cast<double>(hp.size());
      amps.push_back(a);
      if (a > best) {
        best = a;
        best_f = f;
      }
    }
    s.flicker_hz = best_f;
    s.flicker_amplitude_rel = best;
    s.flicker_floor_rel = median_of(amps);
    s.flicker_significant = best > opt_.flicker_line_over_floor * s.flicker_floor_rel;
  }

  // Vignetting: least squares of the mean image against rho^2 in the renderer's normalisation:
  // pinhole offsets over the focal lengths, (u - cx) / fx = (u - cx) / (w / 2) * tan(fov_x / 2),
  // squared radius over the corner's (an ellipse in pixels when the fields of view differ).
  if (sum_images_ > 0) {
    const int cams = stereo_ ? 2 : 1;
    const double cx = 0.5 * (width_ - 1), cy = 0.5 * (height_ - 1);
    const double tx = std::tan(0.5 * opt_.fov_x_rad), ty = std::tan(0.5 * opt_.fov_y_rad);
    const double corner_r2 = (cx / (0.5 * width_) * tx) * (cx / (0.5 * width_) * tx) + (cy / (0.5 * height_) * ty) * (cy / (0.5 * height_) * ty);
    double sr = 0, sv = 0, srr = 0, srv = 0, cnt = 0;
    double corner = 0.0, centre = 0.0, n_corner = 0.0, n_centre = 0.0;
    for (int c = 0; c < cams; ++c) {
      for (int y = 0; y < height_; ++y) {
        for (int xx = 0; xx < width_; ++xx) {
          const double dx = (xx - cx) / (0.5 * width_) * tx, dy = (y - cy) / (0.5 * height_) * ty;
          const double rho2 = (dx * dx + dy * dy) / corner_r2;
          const double v = sum_image_[static_cast<std::size_t>(c) * n_ + static_cast<std::size_t>(y * width_ + xx)] / sum_images_;
          sr += rho2, sv += v, srr += rho2 * rho2, srv += rho2 * v, cnt += 1.0;
          const bool in_corner = (xx < 8 || xx >= width_ - 8) && (y < 8 || y >= height_ - 8);
          const bool in_centre = std::abs(xx - cx) < 8 && std::abs(y - cy) < 8;
          if (in_corner) corner += v, n_corner += 1.0;
          if (in_centre) centre += v, n_centre += 1.0;
        }
      }
    }
    const double b = (cnt * srv - sr * sv) / (cnt * srr - sr * sr);
    const double a = (sv - b * sr) / cnt;
    s.vignetting = a > 0.0 ? -b / a : NAN;
    s.corner_to_centre = centre > 0.0 ? (corner / n_corner) / (centre / n_centre) : NAN;
  }

  // Partly stale frames.
  {
    long rows = 0;
    for (int k : stale_rows_) {
      if (k >= opt_.stale_min_rows) ++s.partly_stale, rows += k;
    }
    s.partly_stale_rate = s.intervals > 0 ? static_cast<double>(s.partly_stale) / s.intervals : NAN;
    s.stale_rows_mean = s.partly_stale > 0 ? static_cast<double>(rows) / s.partly_stale : NAN;
  }

  // Row-timing split.
  {
    std::vector<double> v;
    for (std::size_t k = 0; k < row_split_.size(); ++k) {
      // A stale band (counted above) is a split of its own kind: it would swamp this figure.
      if (std::isfinite(row_split_[k]) && texture_[k] >= opt_.texture_threshold_dn && k > 0 &&
          texture_[k - 1] >= opt_.texture_threshold_dn && stale_rows_[k] < opt_.stale_min_rows &&
          stale_rows_[k - 1] < opt_.stale_min_rows) {
        v.push_back(row_split_[k]);
      }
    }
    s.row_timing_pairs = static_cast<int>(v.size());
    s.row_timing_split_std_intervals = s.row_timing_split_beyond_fraction = NAN;
    if (!v.empty()) {
      const double med = median_of(v);
      std::vector<double> dev;
      int beyond = 0;
      for (double split : v) {
        dev.push_back(std::abs(split - med));
        beyond += std::abs(split) > opt_.row_split_beyond_intervals ? 1 : 0;
      }
      s.row_timing_split_std_intervals = 1.4826 * median_of(dev);
      s.row_timing_split_beyond_fraction = static_cast<double>(beyond) / static_cast<double>(v.size());
    }
  }

  // Sharpness change between consecutive frames.
  {
    std::vector<double> lx, ly;
    for (std::size_t k = 1; k < texture_.size(); ++k) {
      if (!usable_[k] || !usable_[k - 1] || repeated_[k]) continue;
      if (texture_[k] < opt_.texture_threshold_dn || texture_[k - 1] < opt_.texture_threshold_dn) continue;
      if (!(energy_x_[k] > 0.0 && energy_x_[k - 1] > 0.0 && energy_y_[k] > 0.0 && energy_y_[k - 1] > 0.0)) continue;
      lx.push_back(std::log(energy_x_[k] / energy_x_[k - 1]));
      ly.push_back(std::log(energy_y_[k] / energy_y_[k - 1]));
    }
    s.sharpness_pairs = static_cast<int>(lx.size());
    s.sharpness_change_x = std_of(lx);
    s.sharpness_change_y = std_of(ly);
  }

  // Texture.
  int low = 0;
  for (double v : texture_) low += v < opt_.texture_threshold_dn ? 1 : 0;
  s.textureless_frame_fraction = double(low) / static_cast<double>(texture_.size());
  int low_col = 0;
  for (double v : column_energy_) low_col += v < opt_.texture_threshold_dn ? 1 : 0;
  s.textureless_column_fraction = column_energy_.empty() ? NAN : double(low_col) / static_cast<double>(column_energy_.size());
  s.median_texture_dn = median_of(texture_);
  return s;
}

void SensorStatsAccumulator::capture_jitter(SensorStats& s) const {
  s.capture_jitter_std_s = s.capture_jitter_period_fraction = NAN;
  const double med = s.median_interval_s;
  const int hw = opt_.capture_half_window;
  const std::size_t n = stamps_.size();
  if (!(med > 0.0) || n < static_cast<std::size_t>(2 * hw + 2)) return;
  // Pair k: frame k against k - 1. A pair counts when its shift was measured, both frames are
  // textured, and its interval is a regular one (no burst, no gap).
  auto pair_ok = [&](std::size_t k) {
    const double dt = stamps_[k] - stamps_[k - 1];
    return std::isfinite(shift_x_[k]) && dt >= 0.5 * med && dt <= 1.5 * med && texture_[k] >= opt_.texture_threshold_dn &&
           texture_[k - 1] >= opt_.texture_threshold_dn;
  };
  std::vector<double> residuals;
  for (std::size_t k = static_cast<std::size_t>(hw) + 1; k + static_cast<std::size_t>(hw) < n; ++k) {
    bool ok = true;
    double sx = 0.0, sy = 0.0, st = 0.0;
    for (std::size_t j = k - static_cast<std::size_t>(hw); j <= k + static_cast<std::size_t>(hw) && ok; ++j) {
      ok = pair_ok(j);
      if (ok && j != k) sx += shift_x_[j], sy += shift_y_[j], st += stamps_[j] - stamps_[j - 1];
    }
    if (!ok) continue;
    const double vx = sx / st, vy = sy / st, speed = std::hypot(vx, vy);  // px/s
    if (speed * med < opt_.capture_min_shift_px) continue;
    const double along = (shift_x_[k] * vx + shift_y_[k] * vy) / speed;
    const double r = along / speed - (stamps_[k] - stamps_[k - 1]);
    if (std::abs(r) < med) residuals.push_back(r);
  }
  s.capture_residuals = static_cast<int>(residuals.size());
  if (residuals.size() < 20) return;
  s.capture_jitter_std_s = std_of(residuals) / std::sqrt(2.0);
  s.capture_jitter_period_fraction = s.capture_jitter_std_s / med;
}

std::vector<std::uint8_t> static_frames(const std::vector<double>& speed_m_s, const std::vector<double>& rate_rad_s,
                                        const SensorStatsOptions& options) {
  const std::size_t n = std::min(speed_m_s.size(), rate_rad_s.size());
  std::vector<std::uint8_t> out(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = speed_m_s[i] < options.static_speed_m_s && rate_rad_s[i] < options.static_rate_rad_s ? 1 : 0;
  }
  for (std::size_t i = 0; i < n;) {
    if (!out[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && out[j]) ++j;
    if (static_cast<int>(j - i) < options.static_min_frames) std::fill(out.begin() + static_cast<std::ptrdiff_t>(i), out.begin() + static_cast<std::ptrdiff_t>(j), 0);
    i = j;
  }
  return out;
}

}  // namespace edgeflight::offline
