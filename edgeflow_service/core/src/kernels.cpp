#include "kernels.hpp"

#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace edgeflight::edgeflow::detail {

// The common shift 0 gets its own loop: a variable shift count keeps the narrowing loop from
// vectorising well. Widening/narrowing/summing loops are cloned for AVX2 (SSE2 has no packusdw /
// 8-lane widen).
__attribute__((target_clones("avx2", "default"))) void narrow_hist(const HistValue* __restrict h, int length,
                                                                   int shift, std::uint16_t* __restrict out) {
  if (shift == 0) {
    for (int i = 0; i < length; ++i) out[i] = static_cast<std::uint16_t>(h[i]);
  } else {
    for (int i = 0; i < length; ++i) out[i] = static_cast<std::uint16_t>(h[i] >> shift);
  }
}

__attribute__((target_clones("avx2", "default"))) std::int32_t widen_pair(
    const std::uint16_t* __restrict prev, const std::uint16_t* __restrict cur, const HistValue* __restrict full,
    int length, HistValue* __restrict prev_out, HistValue* __restrict cur_out) {
  for (int i = 0; i < length; ++i) prev_out[i] = prev[i];
  for (int i = 0; i < length; ++i) cur_out[i] = cur[i];
  std::int32_t sum = 0;
  for (int i = 0; i < length; ++i) sum += full[i];
  return sum;
}

// A single float accumulator would be a serial add chain; the SSE2 path adds in the same lane
// order as the scalar remainder, so both give identical sums.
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

}  // namespace edgeflight::edgeflow::detail
