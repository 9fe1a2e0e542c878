#include "edgeflow/matching.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

#include "cpu.hpp"
#include "edgeflow/histogram.hpp"
#if defined(EF_HAVE_AVX2_PATH)
#include <immintrin.h>
#endif

namespace edgeflight::edgeflow {

namespace {

constexpr int kMaxShiftLanes = ((2 * kMaxSearch + 1) + 7) & ~7;

// Index j (s = j - D) of the minimum, ties to the smallest |s| (and -s before +s).
inline int argmin_smallest_shift(const std::int32_t* cost, int d, std::int32_t min_cost) {
  if (cost[d] == min_cost) return d;
  for (int m = 1; m <= d; ++m) {
    if (cost[d - m] == min_cost) return d - m;
    if (cost[d + m] == min_cost) return d + m;
  }
  return d;  // unreachable: min_cost is one of the costs
}

#if defined(EF_HAVE_AVX2_PATH)
__attribute__((target("avx2,fma"))) inline __m256i ld(const HistValue* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// The common case D <= 11 (2D+1 <= 24 shifts) with the 24 costs in three AVX2 registers for the
// whole scan: no cost traffic through memory, min / argmin by compare masks. Same results as the
// generic loop below, which serves D > 11 and CPUs without AVX2 (matching_test compares the two
// through D = 11 vs D = 12 on the same data).
__attribute__((target("avx2,fma"))) int match_scan_avx2_24(const HistValue* prev, const HistValue* curp, int w,
                                                           int d, int c, int x_lo, int x_hi, const MatchParams& params,
                                                           float* displacement, std::uint8_t* valid, float* contrast) {
  const int n_shift = 2 * d + 1;
  alignas(32) std::int32_t pad_or[24];
  alignas(32) std::int32_t keep[24];
  for (int j = 0; j < 24; ++j) {
    pad_or[j] = j < n_shift ? 0 : (1 << 30);  // every real cost is < 2^30
    keep[j] = j < n_shift ? -1 : 0;
  }
  const __m256i po0 = _mm256_load_si256(reinterpret_cast<const __m256i*>(pad_or));
  const __m256i po1 = _mm256_load_si256(reinterpret_cast<const __m256i*>(pad_or + 8));
  const __m256i po2 = _mm256_load_si256(reinterpret_cast<const __m256i*>(pad_or + 16));
  const __m256 k0 = _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(keep)));
  const __m256 k1 = _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(keep + 8)));
  const __m256 k2 = _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(keep + 16)));
  __m256i c0 = _mm256_setzero_si256(), c1 = c0, c2 = c0;
  {
    const HistValue* base = curp + (x_lo + c - d);
    for (int k = -w; k <= w; ++k) {
      const __m256i pk = _mm256_set1_epi32(prev[x_lo + k]);
      c0 = _mm256_add_epi32(c0, _mm256_abs_epi32(_mm256_sub_epi32(pk, ld(base + k))));
      c1 = _mm256_add_epi32(c1, _mm256_abs_epi32(_mm256_sub_epi32(pk, ld(base + k + 8))));
      c2 = _mm256_add_epi32(c2, _mm256_abs_epi32(_mm256_sub_epi32(pk, ld(base + k + 16))));
    }
  }
  alignas(32) std::int32_t cost[24];
  int count = 0;
  for (int x = x_lo; x <= x_hi; ++x) {
    if (x > x_lo) {
      const __m256i add = _mm256_set1_epi32(prev[x + w]);
      const __m256i sub = _mm256_set1_epi32(prev[x - w - 1]);
      const HistValue* qa = curp + (x + w + c - d);
      const HistValue* qs = curp + (x - w - 1 + c - d);
      c0 = _mm256_add_epi32(c0, _mm256_sub_epi32(_mm256_abs_epi32(_mm256_sub_epi32(add, ld(qa))),
                                                 _mm256_abs_epi32(_mm256_sub_epi32(sub, ld(qs)))));
      c1 = _mm256_add_epi32(c1, _mm256_sub_epi32(_mm256_abs_epi32(_mm256_sub_epi32(add, ld(qa + 8))),
                                                 _mm256_abs_epi32(_mm256_sub_epi32(sub, ld(qs + 8)))));
      c2 = _mm256_add_epi32(c2, _mm256_sub_epi32(_mm256_abs_epi32(_mm256_sub_epi32(add, ld(qa + 16))),
                                                 _mm256_abs_epi32(_mm256_sub_epi32(sub, ld(qs + 16)))));
    }
    const __m256i m0 = _mm256_or_si256(c0, po0);
    const __m256i m1 = _mm256_or_si256(c1, po1);
    const __m256i m2 = _mm256_or_si256(c2, po2);
    __m256i m = _mm256_min_epi32(_mm256_min_epi32(m0, m1), m2);
    m = _mm256_min_epi32(m, _mm256_permute2x128_si256(m, m, 1));
    m = _mm256_min_epi32(m, _mm256_shuffle_epi32(m, 0x4E));
    m = _mm256_min_epi32(m, _mm256_shuffle_epi32(m, 0xB1));  // every lane holds the minimum
    const std::int32_t min_cost = _mm256_cvtsi256_si32(m);
    const unsigned bits =
        static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(m0, m)))) |
        (static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(m1, m)))) << 8) |
        (static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(m2, m)))) << 16);
    // Ties to the smallest |s|, -s before +s (as argmin_smallest_shift).
    const unsigned pos = bits >> d;                       // bit b: s = +b
    const unsigned neg = bits & ((1u << d) - 1u);         // bit b: s = b - d < 0
    const int dist_pos = pos != 0 ? __builtin_ctz(pos) : 1 << 20;
    const int dist_neg = neg != 0 ? d - (31 - __builtin_clz(neg)) : 1 << 20;
    const int best = dist_pos == 0 ? d : (dist_neg <= dist_pos ? d - dist_neg : d + dist_pos);
    float disp = static_cast<float>(c + best - d);
    if (params.subpixel && best > 0 && best < n_shift - 1) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(cost), c0);
      _mm256_store_si256(reinterpret_cast<__m256i*>(cost + 8), c1);
      _mm256_store_si256(reinterpret_cast<__m256i*>(cost + 16), c2);
      disp += subpixel_offset(cost[best - 1], cost[best], cost[best + 1], params.method);
    }
    displacement[x] = disp;
    valid[x] = 1;
    ++count;
    if (contrast != nullptr) {
      __m256 sv = _mm256_add_ps(_mm256_and_ps(_mm256_cvtepi32_ps(c0), k0), _mm256_and_ps(_mm256_cvtepi32_ps(c1), k1));
      sv = _mm256_add_ps(sv, _mm256_and_ps(_mm256_cvtepi32_ps(c2), k2));
      __m128 h = _mm_add_ps(_mm256_castps256_ps128(sv), _mm256_extractf128_ps(sv, 1));
      h = _mm_add_ps(h, _mm_movehl_ps(h, h));
      h = _mm_add_ss(h, _mm_shuffle_ps(h, h, 1));
      const float sum = _mm_cvtss_f32(h);
      contrast[x] = sum > 0.f ? std::max(0.f, 1.f - static_cast<float>(min_cost) * static_cast<float>(n_shift) / sum) : 0.f;
    }
  }
  return count;
}
#endif

}  // namespace

// AVX2 clone where the CPU has it (runtime dispatch), baseline x86-64 otherwise.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
int match_local(const HistValue* prev, const HistValue* cur, int length, const MatchParams& params,
                float* displacement, std::uint8_t* valid, float* contrast) {
  const int w = params.half_window;
  const int d = params.search;
  const int c = params.centre;
  for (int x = 0; x < length; ++x) {
    displacement[x] = 0.f;
    valid[x] = 0;
  }
  if (contrast != nullptr) {
    for (int x = 0; x < length; ++x) contrast[x] = 0.f;
  }
  if (w < 0 || d < 0 || d > kMaxSearch || length > kMaxImageWidth) return 0;
  const int x_lo = std::max(w, w + d - c);
  const int x_hi = std::min(length - 1 - w, length - 1 - w - d - c);
  if (x_lo > x_hi) return 0;

  const int n_shift = 2 * d + 1;
  // Costs are kept for a multiple of 8 shifts so the per-position loops have no remainder; the
  // extra lanes read a zero-padded copy of `cur` and are masked out of the min and the sum.
  const int n_pad = (n_shift + 7) & ~7;
  alignas(32) HistValue curp[kMaxImageWidth + 32];
  for (int i = 0; i < length; ++i) curp[i] = cur[i];
  for (int i = length; i < length + 32; ++i) curp[i] = 0;
#if defined(EF_HAVE_AVX2_PATH)
  if (n_shift <= 24 && detail::cpu_has_avx2_fma()) {
    return match_scan_avx2_24(prev, curp, w, d, c, x_lo, x_hi, params, displacement, valid, contrast);
  }
#endif
  alignas(32) std::int32_t cost[kMaxShiftLanes];
  alignas(32) std::int32_t pad_or[kMaxShiftLanes];
  alignas(32) std::int32_t keep[kMaxShiftLanes];
  for (int j = 0; j < n_pad; ++j) {
    pad_or[j] = j < n_shift ? 0 : (1 << 30);  // every real cost is < 2^30 (129 bins * 489600)
    keep[j] = j < n_shift ? -1 : 0;
  }
  // Costs at the first position directly; later positions slide the window by one bin, which
  // updates all shifts' costs with two absolute differences each (vectorises across s).
  for (int j = 0; j < n_pad; ++j) {
    const HistValue* q = curp + (x_lo + c + j - d);
    std::int32_t sum = 0;
    for (int k = -w; k <= w; ++k) sum += std::abs(prev[x_lo + k] - q[k]);
    cost[j] = sum;
  }
  int count = 0;
  for (int x = x_lo; x <= x_hi; ++x) {
    if (x > x_lo) {
      const HistValue add = prev[x + w];
      const HistValue sub = prev[x - w - 1];
      const HistValue* __restrict qa = curp + (x + w + c - d);
      const HistValue* __restrict qs = curp + (x - w - 1 + c - d);
      for (int j = 0; j < n_pad; ++j) {
        cost[j] += std::abs(add - qa[j]) - std::abs(sub - qs[j]);
      }
    }
    std::int32_t min_cost = std::numeric_limits<std::int32_t>::max();
    std::int64_t sum = 0;  // int64: 65 costs of < 2^30 each; widening sums vectorise, float ones don't
    for (int j = 0; j < n_pad; ++j) {
      min_cost = std::min(min_cost, cost[j] | pad_or[j]);
      sum += cost[j] & keep[j];
    }
    const int best = argmin_smallest_shift(cost, d, min_cost);
    float disp = static_cast<float>(c + best - d);
    if (params.subpixel && best > 0 && best < n_shift - 1) {
      disp += subpixel_offset(cost[best - 1], cost[best], cost[best + 1], params.method);
    }
    displacement[x] = disp;
    valid[x] = 1;
    ++count;
    if (contrast != nullptr && sum > 0) {
      // (mean - min) / mean with a single division.
      contrast[x] =
          std::max(0.f, 1.f - static_cast<float>(min_cost) * static_cast<float>(n_shift) / static_cast<float>(sum));
    }
  }
  return count;
}

}  // namespace edgeflight::edgeflow
