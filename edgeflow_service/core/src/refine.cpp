#include "edgeflight/edgeflow/refine.hpp"

#include <cmath>

#include "cpu.hpp"
#if defined(EF_HAVE_AVX2_PATH)
#include <immintrin.h>
#endif

namespace edgeflight::edgeflow {
namespace {

struct Sample {
  float value = 0.f;
  float slope = 0.f;
};

// Catmull-Rom at position p in [1, length-3). float: histogram bins are < 2^24, and the sums
// below are accumulated in double. (Tried and measured less accurate on the synthetic
// sequences: a local quadratic around the nearest bin, and an interpolation-free
// averaged-gradient (ESM) linearisation at the rounded shift.)
inline Sample sample(const HistValue* h, float p) {
  const int i = static_cast<int>(p);  // p >= 1: truncation is floor
  const float t = p - static_cast<float>(i);
  const auto p0 = static_cast<float>(h[i - 1]), p1 = static_cast<float>(h[i]);
  const auto p2 = static_cast<float>(h[i + 1]), p3 = static_cast<float>(h[i + 2]);
  const float a = 0.5f * (p3 - p0) + 1.5f * (p1 - p2);
  const float b = p0 - 2.5f * p1 + 2.0f * p2 - 0.5f * p3;
  const float c = 0.5f * (p2 - p0);
  return Sample{((a * t + b) * t + c) * t + p1, (3.0f * a * t + 2.0f * b) * t + c};
}

// Normal-equation sums of one Gauss-Newton step at (c, sl): h00, h01, h11, g0, g1 and the count.
struct Sums {
  float h00 = 0, h01 = 0, h11 = 0, g0 = 0, g1 = 0;
  int n = 0;
};

inline void accumulate_scalar(const HistValue* prev, const HistValue* cur, const std::uint8_t* valid, int x_begin,
                              int x_end, float c, float sl, float xc, float pmax, Sums& s) {
  for (int x = x_begin; x < x_end; ++x) {
    if (valid[x] == 0) continue;
    const float u = static_cast<float>(x) - xc;
    const float p = static_cast<float>(x) + c + sl * u;
    if (!(p >= 1.f) || !(p < pmax)) continue;
    const Sample q = sample(cur, p);
    const float r = q.value - static_cast<float>(prev[x]);
    const float gg = q.slope * q.slope;
    const float gr = q.slope * r;
    s.h00 += gg;
    s.h01 += gg * u;
    s.h11 += gg * u * u;
    s.g0 += gr;
    s.g1 += gr * u;
    ++s.n;
  }
}

#if defined(EF_HAVE_AVX2_PATH)
__attribute__((target("avx2,fma"))) inline float hsum(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_shuffle_ps(s, s, 1));
  return _mm_cvtss_f32(s);
}

// 8 positions at a time; the four Catmull-Rom taps are gathered. Lanes that are invalid or out
// of range gather from a safe index and are masked out of the sums.
__attribute__((target("avx2,fma"))) void accumulate_avx2(const HistValue* prev, const HistValue* cur,
                                                         const std::uint8_t* valid, int length, float c, float sl,
                                                         float xc, float pmax, Sums& out) {
  __m256 h00 = _mm256_setzero_ps(), h01 = h00, h11 = h00, g0 = h00, g1 = h00;
  const __m256 lane = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 one = _mm256_set1_ps(1.f);
  const __m256 vmax = _mm256_set1_ps(pmax);
  const __m256 vc = _mm256_set1_ps(c), vsl = _mm256_set1_ps(sl), vxc = _mm256_set1_ps(xc);
  const __m256 half = _mm256_set1_ps(0.5f), one5 = _mm256_set1_ps(1.5f), two = _mm256_set1_ps(2.f);
  const __m256 two5 = _mm256_set1_ps(2.5f), three = _mm256_set1_ps(3.f);
  int n = 0;
  int x = 0;
  for (; x + 8 <= length; x += 8) {
    const __m128i v8 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(valid + x));
    const __m256i vi = _mm256_cvtepu8_epi32(v8);
    const __m256 xs = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(x)), lane);
    const __m256 u = _mm256_sub_ps(xs, vxc);
    const __m256 p = _mm256_add_ps(xs, _mm256_fmadd_ps(vsl, u, vc));
    const __m256 in_range = _mm256_and_ps(_mm256_cmp_ps(p, one, _CMP_GE_OQ), _mm256_cmp_ps(p, vmax, _CMP_LT_OQ));
    const __m256 m = _mm256_and_ps(in_range, _mm256_castsi256_ps(_mm256_cmpgt_epi32(vi, _mm256_setzero_si256())));
    const int bits = _mm256_movemask_ps(m);
    if (bits == 0) continue;
    n += __builtin_popcount(static_cast<unsigned>(bits));
    const __m256 ps = _mm256_blendv_ps(one, p, m);
    const __m256i i = _mm256_cvttps_epi32(ps);
    const __m256 t = _mm256_sub_ps(ps, _mm256_cvtepi32_ps(i));
    const int* base = reinterpret_cast<const int*>(cur);
    const __m256 p0 = _mm256_cvtepi32_ps(_mm256_i32gather_epi32(base - 1, i, 4));
    const __m256 p1 = _mm256_cvtepi32_ps(_mm256_i32gather_epi32(base, i, 4));
    const __m256 p2 = _mm256_cvtepi32_ps(_mm256_i32gather_epi32(base + 1, i, 4));
    const __m256 p3 = _mm256_cvtepi32_ps(_mm256_i32gather_epi32(base + 2, i, 4));
    const __m256 a = _mm256_fmadd_ps(half, _mm256_sub_ps(p3, p0), _mm256_mul_ps(one5, _mm256_sub_ps(p1, p2)));
    const __m256 b = _mm256_sub_ps(_mm256_fmadd_ps(two, p2, _mm256_fnmadd_ps(two5, p1, p0)), _mm256_mul_ps(half, p3));
    const __m256 cc = _mm256_mul_ps(half, _mm256_sub_ps(p2, p0));
    const __m256 value = _mm256_fmadd_ps(_mm256_fmadd_ps(_mm256_fmadd_ps(a, t, b), t, cc), t, p1);
    const __m256 slope = _mm256_fmadd_ps(_mm256_fmadd_ps(_mm256_mul_ps(three, a), t, _mm256_mul_ps(two, b)), t, cc);
    const __m256 pv = _mm256_cvtepi32_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(prev + x)));
    const __m256 r = _mm256_sub_ps(value, pv);
    const __m256 gm = _mm256_and_ps(slope, m);
    const __m256 gg = _mm256_mul_ps(gm, gm);
    const __m256 gr = _mm256_and_ps(_mm256_mul_ps(gm, r), m);
    const __m256 ggu = _mm256_mul_ps(gg, u);
    h00 = _mm256_add_ps(h00, gg);
    h01 = _mm256_add_ps(h01, ggu);
    h11 = _mm256_fmadd_ps(ggu, u, h11);
    g0 = _mm256_add_ps(g0, gr);
    g1 = _mm256_fmadd_ps(gr, u, g1);
  }
  out.h00 = hsum(h00);
  out.h01 = hsum(h01);
  out.h11 = hsum(h11);
  out.g0 = hsum(g0);
  out.g1 = hsum(g1);
  out.n = n;
  accumulate_scalar(prev, cur, valid, x, length, c, sl, xc, pmax, out);
}
#endif

Sums accumulate(const HistValue* prev, const HistValue* cur, const std::uint8_t* valid, int length, float c,
                float sl, float xc, float pmax) {
  Sums s;
#if defined(EF_HAVE_AVX2_PATH)
  if (detail::cpu_has_avx2_fma()) {
    accumulate_avx2(prev, cur, valid, length, c, sl, xc, pmax, s);
    return s;
  }
#endif
  accumulate_scalar(prev, cur, valid, 0, length, c, sl, xc, pmax, s);
  return s;
}

}  // namespace

LineFit refine_line(const HistValue* prev, const HistValue* cur, int length, const std::uint8_t* valid,
                    const LineFit& start, int iterations) {
  if (!start.valid || length < 6) return start;
  const double xc = 0.5 * (length - 1);
  double centre = start.centre_value;
  double slope = start.slope;
  const double p_max = length - 3.0;
  for (int it = 0; it < iterations; ++it) {
    // float per sample (bins < 2^24), sums of up to 640 terms in float: relative error ~1e-5,
    // far below the sub-pixel resolution that matters here.
    const Sums sm = accumulate(prev, cur, valid, length, static_cast<float>(centre), static_cast<float>(slope),
                               static_cast<float>(xc), static_cast<float>(p_max));
    const float h00 = sm.h00, h01 = sm.h01, h11 = sm.h11, g0 = sm.g0, g1 = sm.g1;
    const int n = sm.n;
    const double det = static_cast<double>(h00) * h11 - static_cast<double>(h01) * h01;
    if (n < 3 || !(det > 0.0)) break;
    const double dc = -(static_cast<double>(h11) * g0 - static_cast<double>(h01) * g1) / det;
    const double ds = -(static_cast<double>(h00) * g1 - static_cast<double>(h01) * g0) / det;
    if (!std::isfinite(dc) || !std::isfinite(ds) || std::abs(centre + dc - start.centre_value) >= 1.0) break;
    centre += dc;
    slope += ds;
  }
  LineFit out = start;
  out.centre_value = centre;
  out.slope = slope;
  out.intercept = centre - slope * xc;
  return out;
}

}  // namespace edgeflight::edgeflow
