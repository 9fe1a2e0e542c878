#include "edgeflight/edgeflow/stereo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include "cpu.hpp"
#include "edgeflight/edgeflow/histogram.hpp"
#if defined(EF_HAVE_AVX2_PATH)
#include <immintrin.h>
#endif
#include "edgeflight/edgeflow/matching.hpp"
#include "edgeflight/edgeflow/refine.hpp"

namespace edgeflight::edgeflow {

namespace {

// sum_{x in [x_lo, x_hi]} |left[x] - right[x - d]| for every d; <= 640 bins * 489600 fits int32.
void stereo_costs_scalar(const HistValue* left_x, const HistValue* right_x, int x_lo, int x_hi, int dmin,
                         int n_disp, std::int64_t* cost) {
  for (int j = 0; j < n_disp; ++j) {
    const HistValue* __restrict r = right_x - (dmin + j);
    std::int32_t c = 0;
    for (int x = x_lo; x <= x_hi; ++x) c += std::abs(left_x[x] - r[x]);
    cost[j] = c;
  }
}

#if defined(EF_HAVE_AVX2_PATH)
__attribute__((target("avx2,fma"))) inline std::int32_t hsum(__m256i acc) {
  __m128i h = _mm_add_epi32(_mm256_castsi256_si128(acc), _mm256_extracti128_si256(acc, 1));
  h = _mm_add_epi32(h, _mm_shuffle_epi32(h, 0x4E));
  h = _mm_add_epi32(h, _mm_shuffle_epi32(h, 0xB1));
  return _mm_cvtsi128_si32(h);
}

// 8 bins per step; the last partial step uses masked loads (no reads outside [x_lo, x_hi]).
__attribute__((target("avx2,fma"))) void stereo_costs_avx2(const HistValue* left_x, const HistValue* right_x,
                                                           int x_lo, int x_hi, int dmin, int n_disp,
                                                           std::int64_t* cost) {
  const int n = x_hi - x_lo + 1;
  const int full = n / 8 * 8;
  alignas(32) std::int32_t lane_mask[8];
  for (int i = 0; i < 8; ++i) lane_mask[i] = i < n - full ? -1 : 0;
  const __m256i tail = _mm256_load_si256(reinterpret_cast<const __m256i*>(lane_mask));
  const HistValue* l = left_x + x_lo;
  int j = 0;
  // Four (then two) disparities per pass share the left loads; r1 = r0 - 1 (next disparity).
  for (; j + 4 <= n_disp; j += 4) {
    const HistValue* r0 = right_x - (dmin + j) + x_lo;
    __m256i acc0 = _mm256_setzero_si256(), acc1 = acc0, acc2 = acc0, acc3 = acc0;
    for (int i = 0; i < full; i += 8) {
      const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(l + i));
      acc0 = _mm256_add_epi32(acc0, _mm256_abs_epi32(_mm256_sub_epi32(
                                        a, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r0 + i)))));
      acc1 = _mm256_add_epi32(acc1, _mm256_abs_epi32(_mm256_sub_epi32(
                                        a, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r0 - 1 + i)))));
      acc2 = _mm256_add_epi32(acc2, _mm256_abs_epi32(_mm256_sub_epi32(
                                        a, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r0 - 2 + i)))));
      acc3 = _mm256_add_epi32(acc3, _mm256_abs_epi32(_mm256_sub_epi32(
                                        a, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r0 - 3 + i)))));
    }
    if (full < n) {
      const __m256i a = _mm256_maskload_epi32(l + full, tail);
      acc0 = _mm256_add_epi32(acc0, _mm256_abs_epi32(_mm256_sub_epi32(a, _mm256_maskload_epi32(r0 + full, tail))));
      acc1 = _mm256_add_epi32(acc1, _mm256_abs_epi32(_mm256_sub_epi32(a, _mm256_maskload_epi32(r0 - 1 + full, tail))));
      acc2 = _mm256_add_epi32(acc2, _mm256_abs_epi32(_mm256_sub_epi32(a, _mm256_maskload_epi32(r0 - 2 + full, tail))));
      acc3 = _mm256_add_epi32(acc3, _mm256_abs_epi32(_mm256_sub_epi32(a, _mm256_maskload_epi32(r0 - 3 + full, tail))));
    }
    cost[j] = hsum(acc0);
    cost[j + 1] = hsum(acc1);
    cost[j + 2] = hsum(acc2);
    cost[j + 3] = hsum(acc3);
  }
  for (; j + 2 <= n_disp; j += 2) {
    const HistValue* r0 = right_x - (dmin + j) + x_lo;
    const HistValue* r1 = r0 - 1;
    __m256i acc0 = _mm256_setzero_si256(), acc1 = acc0;
    for (int i = 0; i < full; i += 8) {
      const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(l + i));
      acc0 = _mm256_add_epi32(acc0, _mm256_abs_epi32(_mm256_sub_epi32(
                                        a, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r0 + i)))));
      acc1 = _mm256_add_epi32(acc1, _mm256_abs_epi32(_mm256_sub_epi32(
                                        a, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r1 + i)))));
    }
    if (full < n) {
      const __m256i a = _mm256_maskload_epi32(l + full, tail);
      acc0 = _mm256_add_epi32(acc0, _mm256_abs_epi32(_mm256_sub_epi32(a, _mm256_maskload_epi32(r0 + full, tail))));
      acc1 = _mm256_add_epi32(acc1, _mm256_abs_epi32(_mm256_sub_epi32(a, _mm256_maskload_epi32(r1 + full, tail))));
    }
    cost[j] = hsum(acc0);
    cost[j + 1] = hsum(acc1);
  }
  for (; j < n_disp; ++j) {
    const HistValue* r = right_x - (dmin + j) + x_lo;
    __m256i acc = _mm256_setzero_si256();
    for (int i = 0; i < full; i += 8) {
      const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(l + i));
      const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + i));
      acc = _mm256_add_epi32(acc, _mm256_abs_epi32(_mm256_sub_epi32(a, b)));
    }
    if (full < n) {
      const __m256i a = _mm256_maskload_epi32(l + full, tail);
      const __m256i b = _mm256_maskload_epi32(r + full, tail);
      acc = _mm256_add_epi32(acc, _mm256_abs_epi32(_mm256_sub_epi32(a, b)));
    }
    cost[j] = hsum(acc);
  }
}
#endif

}  // namespace

StereoMatch match_stereo(const HistValue* left_x, const HistValue* right_x, int length,
                         const StereoParams& params) {
  StereoMatch out;
  const int dmin = params.disparity_min_px;
  const int dmax = params.disparity_max_px;
  const int n_disp = dmax - dmin + 1;
  if (n_disp < 3 || n_disp > kMaxDisparityRange) return out;
  const int x_lo = 1 + std::max(dmax, 0);
  const int x_hi = length - 2 + std::min(dmin, 0);
  if (x_hi - x_lo < 2) return out;

  alignas(32) std::int64_t cost[kMaxDisparityRange];
#if defined(EF_HAVE_AVX2_PATH)
  if (detail::cpu_has_avx2_fma()) {
    stereo_costs_avx2(left_x, right_x, x_lo, x_hi, dmin, n_disp, cost);
  } else {
    stereo_costs_scalar(left_x, right_x, x_lo, x_hi, dmin, n_disp, cost);
  }
#else
  stereo_costs_scalar(left_x, right_x, x_lo, x_hi, dmin, n_disp, cost);
#endif
  std::int64_t sum = 0;
  std::int64_t min_cost = std::numeric_limits<std::int64_t>::max();
  for (int j = 0; j < n_disp; ++j) {
    sum += cost[j];
    min_cost = std::min(min_cost, cost[j]);
  }
  // Ties to the smallest |d|.
  int best = -1;
  int best_abs = std::numeric_limits<int>::max();
  for (int j = 0; j < n_disp; ++j) {
    const int a = std::abs(dmin + j);
    if (cost[j] == min_cost && a < best_abs) {
      best = j;
      best_abs = a;
    }
  }
  if (best <= 0 || best >= n_disp - 1 || sum <= 0) return out;
  float disp = static_cast<float>(dmin + best);
  if (params.subpixel) disp += subpixel_offset(cost[best - 1], cost[best], cost[best + 1], params.method);
  if (params.refine_iterations > 0) {
    // refine_line models cur(x + d(x)) = prev(x): with prev = left, cur = right, d = -disparity.
    std::uint8_t used[kMaxImageWidth] = {};
    for (int x = x_lo; x <= x_hi; ++x) used[x] = 1;
    LineFit start;
    start.valid = true;
    start.count = x_hi - x_lo + 1;
    start.centre_value = -disp;
    const LineFit refined = refine_line(left_x, right_x, length, used, start, params.refine_iterations);
    disp = static_cast<float>(-refined.centre_value);
  }
  const double mean = static_cast<double>(sum) / n_disp;
  out.valid = true;
  out.raw_disparity_px = disp;
  out.contrast = static_cast<float>(std::clamp((mean - static_cast<double>(min_cost)) / mean, 0.0, 1.0));
  return out;
}

StereoParams stereo_params(const Config& config) {
  StereoParams sp;
  sp.disparity_min_px = config.disparity_min_px;
  sp.disparity_max_px = config.disparity_max_px;
  sp.subpixel = config.subpixel;
  sp.method = config.subpixel_method;
  sp.refine_iterations = std::min(config.refine_iterations, 1);  // one step is enough (measured)
  return sp;
}

double focal_length_px(int width_px, double fov_rad) {
  if (width_px <= 0 || !(fov_rad > 0.0) || !(fov_rad < M_PI)) return std::numeric_limits<double>::quiet_NaN();
  return 0.5 * width_px / std::tan(0.5 * fov_rad);
}

double height_from_disparity(double disparity_px, double baseline_m, double focal_px) {
  if (!std::isfinite(disparity_px) || !(disparity_px > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return baseline_m * focal_px / disparity_px;
}

namespace {

double median_in_place(std::vector<double>& v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lo + hi);
}

}  // namespace

OffsetEstimate estimate_disparity_offset(std::span<const double> raw_disparity_px,
                                         std::span<const double> height_m, double baseline_m,
                                         double focal_px) {
  OffsetEstimate est;
  const std::size_t n = std::min(raw_disparity_px.size(), height_m.size());
  std::vector<double> residual;
  residual.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double d = raw_disparity_px[i];
    const double h = height_m[i];
    if (!std::isfinite(d) || !std::isfinite(h) || !(h > 0.0)) continue;
    residual.push_back(d - baseline_m * focal_px / h);
  }
  est.used = static_cast<int>(residual.size());
  if (residual.empty() || !std::isfinite(focal_px)) return est;
  est.offset_px = median_in_place(residual);
  for (double& r : residual) r = std::abs(r - est.offset_px);
  est.mad_px = median_in_place(residual);
  est.valid = true;
  return est;
}

OffsetEstimate estimate_disparity_offset(std::span<const ImageView> left, std::span<const ImageView> right,
                                         std::span<const double> height_m, const Config& config) {
  const std::size_t n = std::min({left.size(), right.size(), height_m.size()});
  std::vector<double> raw(n, std::numeric_limits<double>::quiet_NaN());
  std::vector<HistValue> hl(kMaxImageWidth), hr(kMaxImageWidth);
  const StereoParams sp = stereo_params(config);
  double focal = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const ImageView& l = left[i];
    const ImageView& r = right[i];
    if (l.data == nullptr || r.data == nullptr || l.width != r.width || l.height != r.height ||
        l.width < 3 || l.height < 3 || l.width > kMaxImageWidth || l.height > kMaxImageHeight ||
        l.stride < l.width || r.stride < r.width) {
      continue;
    }
    edge_histogram_x(l, config.gradient, hl.data());
    edge_histogram_x(r, config.gradient, hr.data());
    const StereoMatch m = match_stereo(hl.data(), hr.data(), l.width, sp);
    if (m.valid) raw[i] = m.raw_disparity_px;
    focal = focal_length_px(l.width, config.fov_x_rad);
  }
  return estimate_disparity_offset(raw, height_m, config.baseline_m, focal);
}

}  // namespace edgeflight::edgeflow
