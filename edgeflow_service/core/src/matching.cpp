#include "edgeflight/edgeflow/matching.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

#include "cpu.hpp"
#include "edgeflight/edgeflow/histogram.hpp"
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
// divisions are 8-wide instead of per position. Same results as the generic scan below, which
// serves D > 11 and CPUs without AVX2 (matching_test compares both with the literal formula).

// Phase 1 for the block of nb <= 8 positions from x0: c0..c2 = the 24 costs of the position before
// x0 (of x_lo itself at the first block), slid position by position; row i of blk = position x0 + i.
__attribute__((target("avx2,fma"), always_inline)) inline void slide_block_avx2(
    const HistValue* prev, const HistValue* curp, int w, int d, int c, int x_lo, int x0, int nb, __m256i& c0,
    __m256i& c1, __m256i& c2, std::int32_t* blk) {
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
}

// Phase 2 for one block: col[j * 8 + i] = cost of shift j at position x0 + i.
__attribute__((target("avx2,fma"), always_inline)) inline void resolve_block_avx2(
    const std::int32_t* col, int d, int c, const MatchParams& params, int x0, int nb, float* displacement,
    std::uint8_t* valid, float* contrast) {
  const int n_shift = 2 * d + 1;
  const __m256i lane8 = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 n_f = _mm256_set1_ps(static_cast<float>(n_shift));
  const __m256 zero_f = _mm256_setzero_ps();
  const __m256 half_f = _mm256_set1_ps(0.5f);
  const __m256 one_f = _mm256_set1_ps(1.f);
  const bool equiangular = params.method == SubpixelMethod::kEquiangular;
  // Phase 2: min / argmin in the tie order s = 0, -1, +1, -2, +2, ... as ONE integer min of
  // key = cost << 5 | rank (rank = position in that order, < 32): the smallest key has the
  // smallest cost and, among equal costs, the earliest rank. Costs are < 2^24 ((2W+1) bins of
  // < 2^16), so keys fit int32. The cost sum is exact in int32 (< 24 * 2^24).
  // Two independent min chains (-s and +s side) and two sums, merged at the end.
  __m256i kl = _mm256_slli_epi32(col_at(col, d), 5);
  __m256i kr = kl;
  __m256i sl = col_at(col, d);
  __m256i sr = _mm256_setzero_si256();
  for (int m = 1; m <= d; ++m) {
    const __m256i cl = col_at(col, d - m);
    const __m256i cr = col_at(col, d + m);
    kl = _mm256_min_epi32(kl, _mm256_or_si256(_mm256_slli_epi32(cl, 5), _mm256_set1_epi32(2 * m - 1)));
    kr = _mm256_min_epi32(kr, _mm256_or_si256(_mm256_slli_epi32(cr, 5), _mm256_set1_epi32(2 * m)));
    sl = _mm256_add_epi32(sl, cl);
    sr = _mm256_add_epi32(sr, cr);
  }
  const __m256i kbest = _mm256_min_epi32(kl, kr);
  const __m256i isum = _mm256_add_epi32(sl, sr);
  const __m256i best = _mm256_srai_epi32(kbest, 5);
  const __m256i rank = _mm256_and_si256(kbest, _mm256_set1_epi32(31));
  // rank 0 -> j = d; odd 2m-1 -> d - m; even 2m -> d + m.
  const __m256i mm = _mm256_srli_epi32(_mm256_add_epi32(rank, _mm256_set1_epi32(1)), 1);
  const __m256i odd = _mm256_sub_epi32(_mm256_setzero_si256(), _mm256_and_si256(rank, _mm256_set1_epi32(1)));
  // odd: d - m = d + ((m ^ -1) + 1); even: d + m.
  const __m256i bj = _mm256_add_epi32(_mm256_set1_epi32(d), _mm256_sub_epi32(_mm256_xor_si256(mm, odd), odd));
  const __m256 sum = _mm256_cvtepi32_ps(isum);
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
  __m256 con_v = zero_f;
  if (contrast != nullptr) {
    const __m256 ratio = _mm256_div_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(best), n_f),
                                       _mm256_blendv_ps(one_f, sum, _mm256_cmp_ps(sum, zero_f, _CMP_GT_OQ)));
    const __m256 con = _mm256_max_ps(zero_f, _mm256_sub_ps(one_f, ratio));
    con_v = _mm256_and_ps(con, _mm256_cmp_ps(sum, zero_f, _CMP_GT_OQ));
  }
  if (nb == 8) {  // full block: vector stores (8 scalar stores per array cost ~2k instructions per update)
    _mm256_storeu_ps(displacement + x0, disp);
    if (contrast != nullptr) _mm256_storeu_ps(contrast + x0, con_v);
    const std::uint64_t ones = 0x0101010101010101ull;
    __builtin_memcpy(valid + x0, &ones, 8);
  } else {
    alignas(32) float dv[8];
    alignas(32) float cv[8];
    _mm256_store_ps(dv, disp);
    _mm256_store_ps(cv, con_v);
    for (int i = 0; i < nb; ++i) {
      displacement[x0 + i] = dv[i];
      valid[x0 + i] = 1;
      if (contrast != nullptr) contrast[x0 + i] = cv[i];
    }
  }
}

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
  int count = 0;
  for (int x0 = x_lo; x0 <= x_hi; x0 += 8) {
    const int nb = x_hi - x0 + 1 < 8 ? x_hi - x0 + 1 : 8;
    slide_block_avx2(prev, curp, w, d, c, x_lo, x0, nb, c0, c1, c2, blk);
    for (int j0 = 0; j0 < n_shift; j0 += 8) transpose8(blk, j0, col);
    resolve_block_avx2(col, d, c, params, x0, nb, displacement, valid, contrast);
    count += nb;
  }
  return count;
}
#endif

// Any D <= kMaxSearch. Costs are kept for a multiple of 8 shifts so the per-position loops have no
// remainder; the extra lanes read the zero padding of curp and are masked out of the min and the
// sum. Inlined into both clones of match_local (the AVX2 one vectorises it across shifts).
__attribute__((always_inline)) inline int match_scan_generic(const HistValue* prev, const HistValue* curp, int w,
                                                             int d, int c, int x_lo, int x_hi,
                                                             const MatchParams& params, float* displacement,
                                                             std::uint8_t* valid, float* contrast) {
  const int n_shift = 2 * d + 1;
  const int n_pad = (n_shift + 7) & ~7;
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

  // Zero-padded copy of cur: the scans read up to 31 bins past the end.
  alignas(32) HistValue curp[kMaxImageWidth + 32];
  HistValue lo = 0, hi = 0;
  for (int i = 0; i < length; ++i) {
    curp[i] = cur[i];
    lo = std::min(lo, std::min(cur[i], prev[i]));
    hi = std::max(hi, std::max(cur[i], prev[i]));
  }
  for (int i = length; i < length + 32; ++i) curp[i] = 0;
#if defined(EF_HAVE_AVX2_PATH)
  // The blocked scan packs cost << 5 into int32: every cost must stay below 2^26.
  const bool small_costs = static_cast<std::int64_t>(hi) - lo < (std::int64_t{1} << 26) / (2 * w + 1);
  if (2 * d + 1 <= 24 && small_costs && detail::cpu_has_avx2_fma()) {
    return match_scan_avx2_24_blocked(prev, curp, w, d, c, x_lo, x_hi, params, displacement, valid, contrast);
  }
#endif
  return match_scan_generic(prev, curp, w, d, c, x_lo, x_hi, params, displacement, valid, contrast);
}

}  // namespace edgeflight::edgeflow
