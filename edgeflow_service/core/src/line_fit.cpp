#include "edgeflight/edgeflow/line_fit.hpp"

#include <algorithm>
#include <cmath>

#include "cpu.hpp"
#if defined(EF_HAVE_AVX2_PATH)
#include <immintrin.h>
#endif

namespace edgeflight::edgeflow {
namespace {

// Sums in the centred abscissa u = x - x_c (well conditioned; the centre value is the fitted
// offset directly). Residual from the closed form SS_res = Cvv - slope * Cuv.
struct Sums {
  double su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
  int n = 0;
  void add(double u, double v, double sign) {
    su += sign * u;
    sv += sign * v;
    suu += sign * u * u;
    suv += sign * u * v;
    svv += sign * v * v;
  }
};

#if defined(EF_HAVE_AVX2_PATH)
__attribute__((target("avx2,fma"))) inline double hsum4(__m256d v) {
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

// Branch-free, 4 positions per step in double (invalid positions weigh 0 and their values are
// masked to 0 before squaring, whatever they hold).
__attribute__((target("avx2,fma"))) Sums accumulate_avx2(const float* values, const std::uint8_t* valid, int length,
                                                         double xc, int& done) {
  __m256d sw = _mm256_setzero_pd(), su = sw, sv = sw, suu = sw, suv = sw, svv = sw;
  const __m256d step = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
  const __m256d one = _mm256_set1_pd(1.0);
  int x = 0;
  for (; x + 4 <= length; x += 4) {
    std::uint32_t v4 = 0;
    __builtin_memcpy(&v4, valid + x, 4);
    const __m128i vb = _mm_cvtepu8_epi32(_mm_cvtsi32_si128(static_cast<int>(v4)));
    const __m256d m = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm_cmpgt_epi32(vb, _mm_setzero_si128())));
    const __m256d u = _mm256_add_pd(_mm256_set1_pd(x - xc), step);
    const __m256d v = _mm256_and_pd(_mm256_cvtps_pd(_mm_loadu_ps(values + x)), m);
    const __m256d w = _mm256_and_pd(one, m);
    const __m256d wu = _mm256_mul_pd(w, u);
    sw = _mm256_add_pd(sw, w);
    su = _mm256_add_pd(su, wu);
    sv = _mm256_add_pd(sv, v);
    suu = _mm256_fmadd_pd(wu, u, suu);
    suv = _mm256_fmadd_pd(u, v, suv);
    svv = _mm256_fmadd_pd(v, v, svv);
  }
  Sums s;
  s.n = static_cast<int>(hsum4(sw) + 0.5);
  s.su = hsum4(su);
  s.sv = hsum4(sv);
  s.suu = hsum4(suu);
  s.suv = hsum4(suv);
  s.svv = hsum4(svv);
  done = x;
  return s;
}

// Trimming pass over [0, 8 * (length / 8)): valid positions whose residual exceeds `limit` are
// marked 2 and taken out of `sums`. Same float operations in the same order as the scalar test in
// fit_line_trimmed (separate mul and add, no FMA), so the same decisions; outliers are rare, so
// only the flagged ones are visited, in x order (the sums see the same subtractions). Returns
// the first position not examined; adds the removed count to `removed`. Target avx2 WITHOUT fma:
// GCC would otherwise contract the mul/add (intrinsics included) and the sums into FMAs.
__attribute__((target("avx2"))) int trim_avx2(const float* values, std::uint8_t* valid, int length, float c,
                                          float sl, float xcf, float limit, double xc, Sums& sums, int& removed) {
  const __m256 step = _mm256_setr_ps(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
  const __m256 cv = _mm256_set1_ps(c), slv = _mm256_set1_ps(sl), xcv = _mm256_set1_ps(xcf);
  const __m256 lv = _mm256_set1_ps(limit), sign = _mm256_set1_ps(-0.f);
  int x0 = 0;
  for (; x0 + 8 <= length; x0 += 8) {
    const __m256 t = _mm256_sub_ps(_mm256_add_ps(_mm256_set1_ps(static_cast<float>(x0)), step), xcv);
    const __m256 r = _mm256_sub_ps(_mm256_loadu_ps(values + x0), _mm256_add_ps(cv, _mm256_mul_ps(slv, t)));
    unsigned m = static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_andnot_ps(sign, r), lv, _CMP_GT_OQ)));
    if (m == 0) continue;
    std::uint64_t v8 = 0;
    __builtin_memcpy(&v8, valid + x0, 8);
    const __m128i zero8 = _mm_cmpeq_epi8(_mm_cvtsi64_si128(static_cast<long long>(v8)), _mm_setzero_si128());
    m &= ~static_cast<unsigned>(_mm_movemask_epi8(zero8));
    for (; m != 0; m &= m - 1) {
      const int x = x0 + __builtin_ctz(m);
      valid[x] = 2;
      sums.add(x - xc, values[x], -1.0);
      --sums.n;
      ++removed;
    }
  }
  return x0;
}
#endif

// Four interleaved partial sums: the adds of one accumulator form a serial chain (FP add
// latency), four chains run in parallel.
Sums accumulate(const float* values, const std::uint8_t* valid, int length, double xc) {
#if defined(EF_HAVE_AVX2_PATH)
  if (detail::cpu_has_avx2_fma()) {
    int done = 0;
    Sums s = accumulate_avx2(values, valid, length, xc, done);
    for (int x = done; x < length; ++x) {
      if (valid[x] == 0) continue;
      s.add(x - xc, values[x], 1.0);
      ++s.n;
    }
    return s;
  }
#endif
  Sums p[4];
  int x = 0;
  for (; x + 4 <= length; x += 4) {
    for (int k = 0; k < 4; ++k) {
      if (valid[x + k] == 0) continue;
      p[k].add(x + k - xc, values[x + k], 1.0);
      ++p[k].n;
    }
  }
  for (; x < length; ++x) {
    if (valid[x] == 0) continue;
    p[0].add(x - xc, values[x], 1.0);
    ++p[0].n;
  }
  Sums s;
  for (const Sums& q : p) {
    s.su += q.su;
    s.sv += q.sv;
    s.suu += q.suu;
    s.suv += q.suv;
    s.svv += q.svv;
    s.n += q.n;
  }
  return s;
}

LineFit solve(const Sums& s, double xc) {
  LineFit fit;
  fit.count = s.n;
  if (s.n < 2) return fit;
  const double mu = s.su / s.n;
  const double mv = s.sv / s.n;
  const double cuu = s.suu - s.su * mu;
  const double cuv = s.suv - s.su * mv;
  const double cvv = s.svv - s.sv * mv;
  if (!(cuu > 0.0)) return fit;
  fit.slope = cuv / cuu;
  fit.centre_value = mv - fit.slope * mu;
  fit.intercept = fit.centre_value - fit.slope * xc;
  fit.rms_residual = std::sqrt(std::max(0.0, cvv - fit.slope * cuv) / s.n);
  fit.valid = std::isfinite(fit.slope) && std::isfinite(fit.centre_value);
  return fit;
}

}  // namespace

LineFit fit_line(const float* values, const std::uint8_t* valid, int length) {
  const double xc = 0.5 * (length - 1);
  return solve(accumulate(values, valid, length, xc), xc);
}

LineFit fit_line_trimmed(const float* values, std::uint8_t* valid, int length, double trim_sigma,
                         double trim_floor) {
  const double xc = 0.5 * (length - 1);
  Sums sums = accumulate(values, valid, length, xc);
  const LineFit first = solve(sums, xc);
  if (!first.valid) return first;
  const auto limit = static_cast<float>(std::max(trim_sigma * first.rms_residual, trim_floor));
  const auto c = static_cast<float>(first.centre_value);
  const auto sl = static_cast<float>(first.slope);
  const auto xcf = static_cast<float>(xc);
  const auto outlier = [&](int x) { return std::abs(values[x] - (c + sl * (static_cast<float>(x) - xcf))) > limit; };
  // Refit by taking the outliers out of the sums (no second pass over all positions). Removed
  // positions are marked 2 first so the rare "fewer than 2 left" case can be undone.
  int removed = 0;
  int x0 = 0;
#if defined(EF_HAVE_AVX2_PATH)
  if (detail::cpu_has_avx2_fma()) x0 = trim_avx2(values, valid, length, c, sl, xcf, limit, xc, sums, removed);
#endif
  for (int x = x0; x < length; ++x) {
    if (valid[x] != 0 && outlier(x)) {
      valid[x] = 2;
      sums.add(x - xc, values[x], -1.0);
      --sums.n;
      ++removed;
    }
  }
  if (removed == 0) return first;
  const bool keep_first = sums.n < 2;
  for (int x = 0; x < length; ++x) {
    if (valid[x] == 2) valid[x] = keep_first ? 1 : 0;
  }
  return keep_first ? first : solve(sums, xc);
}

}  // namespace edgeflight::edgeflow
