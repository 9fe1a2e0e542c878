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

// 8x8 transpose of 32-bit lanes: row-major blk (row stride 24) columns [j0, j0+8) -> col[j0..j0+7]
// (each an 8-lane vector over the block's positions).
__attribute__((target("avx2,fma"))) inline void transpose8(const std::int32_t* blk, int j0, std::int32_t* col) {
  __m256i r[8];
  for (int i = 0; i < 8; ++i) r[i] = _mm256_load_si256(reinterpret_cast<const __m256i*>(blk + i * 24 + j0));
  const __m256i t0 = _mm256_unpacklo_epi32(r[0], r[1]), t1 = _mm256_unpackhi_epi32(r[0], r[1]);
  const __m256i t2 = _mm256_unpacklo_epi32(r[2], r[3]), t3 = _mm256_unpackhi_epi32(r[2], r[3]);
  const __m256i t4 = _mm256_unpacklo_epi32(r[4], r[5]), t5 = _mm256_unpackhi_epi32(r[4], r[5]);
  const __m256i t6 = _mm256_unpacklo_epi32(r[6], r[7]), t7 = _mm256_unpackhi_epi32(r[6], r[7]);
  const __m256i u0 = _mm256_unpacklo_epi64(t0, t2), u1 = _mm256_unpackhi_epi64(t0, t2);
  const __m256i u2 = _mm256_unpacklo_epi64(t1, t3), u3 = _mm256_unpackhi_epi64(t1, t3);
  const __m256i u4 = _mm256_unpacklo_epi64(t4, t6), u5 = _mm256_unpackhi_epi64(t4, t6);
  const __m256i u6 = _mm256_unpacklo_epi64(t5, t7), u7 = _mm256_unpackhi_epi64(t5, t7);
  __m256i* out = reinterpret_cast<__m256i*>(col + j0 * 8);
  _mm256_store_si256(out + 0, _mm256_permute2x128_si256(u0, u4, 0x20));
  _mm256_store_si256(out + 1, _mm256_permute2x128_si256(u1, u5, 0x20));
  _mm256_store_si256(out + 2, _mm256_permute2x128_si256(u2, u6, 0x20));
  _mm256_store_si256(out + 3, _mm256_permute2x128_si256(u3, u7, 0x20));
  _mm256_store_si256(out + 4, _mm256_permute2x128_si256(u0, u4, 0x31));
  _mm256_store_si256(out + 5, _mm256_permute2x128_si256(u1, u5, 0x31));
  _mm256_store_si256(out + 6, _mm256_permute2x128_si256(u2, u6, 0x31));
  _mm256_store_si256(out + 7, _mm256_permute2x128_si256(u3, u7, 0x31));
}

__attribute__((target("avx2,fma"))) inline __m256i col_at(const std::int32_t* col, int j) {
  return _mm256_load_si256(reinterpret_cast<const __m256i*>(col + j * 8));
}

// The common case D <= 11 (2D+1 <= 24 shifts). Phase 1 slides the 24 costs of one position in
// three AVX2 registers (two absolute differences per shift per position) and stores them, 8
// positions per block; phase 2 does min / argmin (in the tie order), sub-pixel and contrast for
// the 8 positions at once, reading the block column-wise after 8x8 transposes, so the reductions and
// divisions are 8-wide instead of per position. Same results as the generic loop below, which
// serves D > 11 and CPUs without AVX2 (matching_test compares both with the literal formula).
__attribute__((target("avx2,fma"))) int match_scan_avx2_24_blocked(const HistValue* prev, const HistValue* curp,
                                                                   int w, int d, int c, int x_lo, int x_hi,
                                                                   const MatchParams& params, float* displacement,
                                                                   std::uint8_t* valid, float* contrast) {
  const int n_shift = 2 * d + 1;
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
  alignas(32) std::int32_t blk[8 * 24];
  alignas(32) std::int32_t col[24 * 8];  // col[j * 8 + i]: shift j, position i of the block
  const __m256i lane8 = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 n_f = _mm256_set1_ps(static_cast<float>(n_shift));
  const __m256 zero_f = _mm256_setzero_ps();
  const __m256 half_f = _mm256_set1_ps(0.5f);
  const __m256 one_f = _mm256_set1_ps(1.f);
  const bool equiangular = params.method == SubpixelMethod::kEquiangular;
  int count = 0;
  for (int x0 = x_lo; x0 <= x_hi; x0 += 8) {
    const int nb = x_hi - x0 + 1 < 8 ? x_hi - x0 + 1 : 8;
    // Phase 1.
    for (int i = 0; i < nb; ++i) {
      const int x = x0 + i;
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
      _mm256_store_si256(reinterpret_cast<__m256i*>(blk + i * 24), c0);
      _mm256_store_si256(reinterpret_cast<__m256i*>(blk + i * 24 + 8), c1);
      _mm256_store_si256(reinterpret_cast<__m256i*>(blk + i * 24 + 16), c2);
    }
    for (int i = nb; i < 8; ++i) {  // unused lanes: copies of the last row (never stored)
      for (int j = 0; j < 24; ++j) blk[i * 24 + j] = blk[(nb - 1) * 24 + j];
    }
    for (int j0 = 0; j0 < n_shift; j0 += 8) transpose8(blk, j0, col);
    // Phase 2: shifts in the tie order s = 0, -1, +1, -2, +2, ...; strict "<" keeps the earlier.
    __m256i best = col_at(col, d);
    __m256i bj = _mm256_set1_epi32(d);
    __m256 sum = _mm256_cvtepi32_ps(best);
    for (int m = 1; m <= d; ++m) {
      for (const int j : {d - m, d + m}) {
        const __m256i cj = col_at(col, j);
        const __m256i lt = _mm256_cmpgt_epi32(best, cj);
        best = _mm256_min_epi32(best, cj);
        bj = _mm256_blendv_epi8(bj, _mm256_set1_epi32(j), lt);
        sum = _mm256_add_ps(sum, _mm256_cvtepi32_ps(cj));
      }
    }
    // Neighbours of the minimum (index clamped into the row; masked below when at +-D).
    const __m256i jm = _mm256_max_epi32(_mm256_sub_epi32(bj, _mm256_set1_epi32(1)), _mm256_setzero_si256());
    const __m256i jp = _mm256_min_epi32(_mm256_add_epi32(bj, _mm256_set1_epi32(1)), _mm256_set1_epi32(23));
    const __m256i cm = _mm256_i32gather_epi32(col, _mm256_add_epi32(_mm256_slli_epi32(jm, 3), lane8), 4);
    const __m256i cp = _mm256_i32gather_epi32(col, _mm256_add_epi32(_mm256_slli_epi32(jp, 3), lane8), 4);
    __m256 disp = _mm256_cvtepi32_ps(_mm256_add_epi32(bj, _mm256_set1_epi32(c - d)));
    if (params.subpixel) {
      const __m256 fm = _mm256_cvtepi32_ps(cm), f0 = _mm256_cvtepi32_ps(best), fp = _mm256_cvtepi32_ps(cp);
      const __m256 num = _mm256_sub_ps(fm, fp);
      const __m256 den = equiangular ? _mm256_mul_ps(_mm256_set1_ps(2.f), _mm256_sub_ps(_mm256_max_ps(fm, fp), f0))
                                     : _mm256_mul_ps(_mm256_set1_ps(2.f), _mm256_add_ps(_mm256_sub_ps(fm, f0),
                                                                                         _mm256_sub_ps(fp, f0)));
      const __m256i interior = _mm256_and_si256(_mm256_cmpgt_epi32(bj, _mm256_setzero_si256()),
                                                _mm256_cmpgt_epi32(_mm256_set1_epi32(n_shift - 1), bj));
      const __m256 ok = _mm256_and_ps(_mm256_castsi256_ps(interior), _mm256_cmp_ps(den, zero_f, _CMP_GT_OQ));
      const __m256 safe_den = _mm256_blendv_ps(one_f, den, ok);
      __m256 off = _mm256_div_ps(num, safe_den);
      off = _mm256_min_ps(_mm256_max_ps(off, _mm256_sub_ps(zero_f, half_f)), half_f);
      disp = _mm256_add_ps(disp, _mm256_and_ps(off, ok));
    }
    alignas(32) float dv[8];
    alignas(32) float cv[8];
    _mm256_store_ps(dv, disp);
    if (contrast != nullptr) {
      const __m256 ratio = _mm256_div_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(best), n_f),
                                         _mm256_blendv_ps(one_f, sum, _mm256_cmp_ps(sum, zero_f, _CMP_GT_OQ)));
      const __m256 con = _mm256_max_ps(zero_f, _mm256_sub_ps(one_f, ratio));
      _mm256_store_ps(cv, _mm256_and_ps(con, _mm256_cmp_ps(sum, zero_f, _CMP_GT_OQ)));
    }
    for (int i = 0; i < nb; ++i) {
      displacement[x0 + i] = dv[i];
      valid[x0 + i] = 1;
      if (contrast != nullptr) contrast[x0 + i] = cv[i];
    }
    count += nb;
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
    return match_scan_avx2_24_blocked(prev, curp, w, d, c, x_lo, x_hi, params, displacement, valid, contrast);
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
