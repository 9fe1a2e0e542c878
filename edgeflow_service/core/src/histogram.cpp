#include "edgeflight/edgeflow/histogram.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include "cpu.hpp"
#if defined(EF_HAVE_AVX2_PATH)
#include <immintrin.h>
#endif

namespace edgeflight::edgeflow {
namespace {

// Column sums are accumulated in uint16 (8 lanes per SSE register instead of 4) and flushed
// into the int32 histogram before they can overflow.
constexpr int kCentralRowsPerFlush = 65535 / 255;   // 257
constexpr int kSobelRowsPerFlush = 65535 / 1020;    // 64

inline void flush(std::uint16_t* acc, HistValue* hist, int w) {
  for (int x = 0; x < w; ++x) {
    hist[x] += acc[x];
    acc[x] = 0;
  }
}

// 16 zero bytes then 16 0xFF: loading 16 bytes at offset k gives a mask whose first 16-k lanes are 0.
alignas(16) constexpr std::uint8_t kTailMask[32] = {0,    0,    0,    0,    0,    0,    0,    0,
                                                   0,    0,    0,    0,    0,    0,    0,    0,
                                                   0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
                                                   0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};

#if defined(__SSE2__)
// |a - b| of 16 uint8 lanes as (a -sat b) | (b -sat a).
inline __m128i absdiff_u8(__m128i a, __m128i b) { return _mm_or_si128(_mm_subs_epu8(a, b), _mm_subs_epu8(b, a)); }

// Column sums of |I(x+1) - I(x-1)| over x in [1, w-2] with 16-lane chunks. The last, overlapping
// chunk (masked to the lanes not done yet) accumulates in registers across rows: adding it to
// memory just written at another offset would stall store-to-load forwarding every row.
struct CentralXAccumulator {
  int w = 0;
  int regular_end = 1;  // chunks cover [1, regular_end)
  int tail_x0 = 0;      // first lane of the overlapping tail chunk
  bool has_tail = false;
  __m128i tail_mask = _mm_setzero_si128();
  __m128i tail_lo = _mm_setzero_si128();
  __m128i tail_hi = _mm_setzero_si128();

  explicit CentralXAccumulator(int width) : w(width) {
    regular_end = 1 + 16 * ((w - 2) / 16);
    has_tail = regular_end < w - 1;
    tail_x0 = w - 1 - 16;
    if (has_tail) {
      tail_mask = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kTailMask + 16 - (regular_end - tail_x0)));
    }
  }
  void row(const std::uint8_t* __restrict r, std::uint16_t* __restrict acc) {
    const __m128i zero = _mm_setzero_si128();
    for (int x = 1; x < regular_end; x += 16) {
      const __m128i d = absdiff_u8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r + x + 1)),
                                   _mm_loadu_si128(reinterpret_cast<const __m128i*>(r + x - 1)));
      __m128i* p = reinterpret_cast<__m128i*>(acc + x);
      _mm_storeu_si128(p, _mm_add_epi16(_mm_loadu_si128(p), _mm_unpacklo_epi8(d, zero)));
      _mm_storeu_si128(p + 1, _mm_add_epi16(_mm_loadu_si128(p + 1), _mm_unpackhi_epi8(d, zero)));
    }
    if (has_tail) {
      const __m128i d = _mm_and_si128(absdiff_u8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r + tail_x0 + 1)),
                                                 _mm_loadu_si128(reinterpret_cast<const __m128i*>(r + tail_x0 - 1))),
                                      tail_mask);
      tail_lo = _mm_add_epi16(tail_lo, _mm_unpacklo_epi8(d, zero));
      tail_hi = _mm_add_epi16(tail_hi, _mm_unpackhi_epi8(d, zero));
    }
  }
  void flush_tail(HistValue* hist) {
    if (!has_tail) return;
    alignas(16) std::uint16_t t[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(t), tail_lo);
    _mm_store_si128(reinterpret_cast<__m128i*>(t + 8), tail_hi);
    for (int i = 0; i < 16; ++i) hist[tail_x0 + i] += t[i];
    tail_lo = tail_hi = _mm_setzero_si128();
  }
};
#endif

inline void central_x_row_scalar(const std::uint8_t* __restrict r, std::uint16_t* __restrict acc, int w) {
  for (int x = 1; x < w - 1; ++x) {
    const int a = r[x + 1];
    const int b = r[x - 1];
    acc[x] = static_cast<std::uint16_t>(acc[x] + (a > b ? a - b : b - a));
  }
}

inline HistValue central_y_row(const std::uint8_t* __restrict up, const std::uint8_t* __restrict down, int w) {
  HistValue s = 0;
  int x = 0;
#if defined(__SSE2__)
  __m128i sum = _mm_setzero_si128();
  for (; x + 16 <= w; x += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(up + x));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(down + x));
    sum = _mm_add_epi64(sum, _mm_sad_epu8(a, b));  // psadbw: exactly sum |a - b| per 8 bytes
  }
  if (x < w && w >= 16) {
    const int x0 = w - 16;
    const __m128i mask = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kTailMask + 16 - (x - x0)));
    const __m128i a = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(up + x0)), mask);
    const __m128i b = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(down + x0)), mask);
    sum = _mm_add_epi64(sum, _mm_sad_epu8(a, b));
    x = w;
  }
  s = static_cast<HistValue>(_mm_cvtsi128_si32(sum) + _mm_cvtsi128_si32(_mm_srli_si128(sum, 8)));
#endif
  for (; x < w; ++x) {
    s += std::abs(static_cast<int>(down[x]) - static_cast<int>(up[x]));
  }
  return s;
}

#if defined(EF_HAVE_AVX2_PATH)
// One 32-column block of the AVX2 central-difference hist_x (central_avx2, central_band_x_avx2):
// its column sums stay in registers over the rows; mask32: 32 bytes, 0xFF for the lanes to count
// (only the tail block is masked; Masked = false skips the AND).
// Rows [r0, r1) only (all rows for the full histogram).
template <bool Masked>
__attribute__((target("avx2"))) void central_avx2_block(const ImageView& img, int x0, const std::uint8_t* mask32,
                                                        HistValue* hist_x, int r0, int r1) {
  const int h = r1;
  const std::ptrdiff_t stride = img.stride;
  const __m256i zero = _mm256_setzero_si256();
  const __m256i mask = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(mask32));
  for (int y0 = r0; y0 < h; y0 += kCentralRowsPerFlush) {
    const int y1 = y0 + kCentralRowsPerFlush < h ? y0 + kCentralRowsPerFlush : h;
    __m256i lo = zero, hi = zero;
    const std::uint8_t* r = img.data + y0 * stride + x0;
    int y = y0;
    // Two rows per step: interleaving their byte differences and maddubs with ones adds them
    // per column straight into 16 bits (<= 510, exact), in the same lane layout as the
    // unpack-with-zero below.
    const __m256i ones = _mm256_set1_epi8(1);
#pragma GCC unroll 2
    for (; y + 1 < y1; y += 2, r += 2 * stride) {
      const __m256i a0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + 1));
      const __m256i b0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r - 1));
      const __m256i a1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + stride + 1));
      const __m256i b1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + stride - 1));
      __m256i d0 = _mm256_or_si256(_mm256_subs_epu8(a0, b0), _mm256_subs_epu8(b0, a0));
      __m256i d1 = _mm256_or_si256(_mm256_subs_epu8(a1, b1), _mm256_subs_epu8(b1, a1));
      if constexpr (Masked) {
        d0 = _mm256_and_si256(d0, mask);
        d1 = _mm256_and_si256(d1, mask);
      }
      lo = _mm256_add_epi16(lo, _mm256_maddubs_epi16(_mm256_unpacklo_epi8(d0, d1), ones));
      hi = _mm256_add_epi16(hi, _mm256_maddubs_epi16(_mm256_unpackhi_epi8(d0, d1), ones));
    }
    for (; y < y1; ++y, r += stride) {
      const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + 1));
      const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r - 1));
      __m256i d = _mm256_or_si256(_mm256_subs_epu8(a, b), _mm256_subs_epu8(b, a));
      if constexpr (Masked) d = _mm256_and_si256(d, mask);
      lo = _mm256_add_epi16(lo, _mm256_unpacklo_epi8(d, zero));
      hi = _mm256_add_epi16(hi, _mm256_unpackhi_epi8(d, zero));
    }
    // unpack works per 128-bit half: lo = columns 0-7 | 16-23, hi = 8-15 | 24-31. Widened to
    // int32 and added 8 columns at a time (a scalar loop here cost ~100 instructions per block).
    const __m256i parts[4] = {_mm256_cvtepu16_epi32(_mm256_castsi256_si128(lo)),
                              _mm256_cvtepu16_epi32(_mm256_castsi256_si128(hi)),
                              _mm256_cvtepu16_epi32(_mm256_extracti128_si256(lo, 1)),
                              _mm256_cvtepu16_epi32(_mm256_extracti128_si256(hi, 1))};
    for (int q = 0; q < 4; ++q) {
      __m256i* dst = reinterpret_cast<__m256i*>(hist_x + x0 + 8 * q);
      _mm256_storeu_si256(dst, _mm256_add_epi32(_mm256_loadu_si256(dst), parts[q]));
    }
  }
}

// 4 x uint64 partial sums of |dn - up| over a row of w >= 32 bytes: 32-byte chunks up to `full`,
// then the last 32 bytes with the lanes before `full` masked (tm).
__attribute__((target("avx2"))) inline __m256i row_sad_avx2(const std::uint8_t* up, const std::uint8_t* dn, int w,
                                                            int full, __m256i tm) {
  __m256i sum = _mm256_setzero_si256();
  for (int xx = 0; xx < full; xx += 32) {
    sum = _mm256_add_epi64(sum, _mm256_sad_epu8(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(up + xx)),
                                                _mm256_loadu_si256(reinterpret_cast<const __m256i*>(dn + xx))));
  }
  if (full < w) {
    const __m256i a = _mm256_and_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(up + w - 32)), tm);
    const __m256i b = _mm256_and_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(dn + w - 32)), tm);
    sum = _mm256_add_epi64(sum, _mm256_sad_epu8(a, b));
  }
  return sum;
}

// AVX2 central-difference histograms, column-block order: each 32-column block keeps its column
// sums in registers over all rows (no accumulator traffic through memory); the last block
// overlaps the previous one with the already-counted lanes masked. Requires w >= 34.
__attribute__((target("avx2"))) void central_avx2(const ImageView& img, HistValue* hist_x, HistValue* hist_y) {
  const int w = img.width;
  const int h = img.height;
  const std::ptrdiff_t stride = img.stride;
  for (int x = 0; x < w; ++x) hist_x[x] = 0;
  alignas(32) std::uint8_t m[32];
  for (int i = 0; i < 32; ++i) m[i] = 0xFF;
  int x = 1;
  for (; x + 32 <= w - 1; x += 32) central_avx2_block<false>(img, x, m, hist_x, 0, h);
  if (x < w - 1) {
    const int x0 = w - 1 - 32;
    for (int i = 0; i < 32; ++i) m[i] = x0 + i >= x ? 0xFF : 0;
    central_avx2_block<true>(img, x0, m, hist_x, 0, h);
  }
  hist_x[0] = 0;
  hist_x[w - 1] = 0;
  if (hist_y == nullptr) return;
  hist_y[0] = 0;
  hist_y[h - 1] = 0;
  alignas(32) std::uint8_t tail_mask[32];
  const int full = w / 32 * 32;
  for (int i = 0; i < 32; ++i) tail_mask[i] = (w - 32 + i) >= full ? 0xFF : 0;
  const __m256i tm = _mm256_load_si256(reinterpret_cast<const __m256i*>(tail_mask));
  // Two rows per reduction: a row's lane sums are < 2^32 (w * 255), so row y + 1 goes into the
  // upper 32 bits of each lane and one horizontal add yields hist_y[y] and hist_y[y + 1] as one
  // 64-bit store (the reduction was most of the per-row cost).
  int y = 1;
  for (; y + 1 < h - 1; y += 2) {
    const std::uint8_t* up = img.data + (y - 1) * stride;  // rows y-1 .. y+2
    const __m256i both = _mm256_add_epi64(row_sad_avx2(up, up + 2 * stride, w, full, tm),
                                          _mm256_slli_epi64(row_sad_avx2(up + stride, up + 3 * stride, w, full, tm), 32));
    const __m128i s2 = _mm_add_epi64(_mm256_castsi256_si128(both), _mm256_extracti128_si256(both, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(hist_y + y), _mm_add_epi64(s2, _mm_srli_si128(s2, 8)));
  }
  if (y < h - 1) {
    const std::uint8_t* up = img.data + (y - 1) * stride;
    const __m256i sum = row_sad_avx2(up, up + 2 * stride, w, full, tm);
    const __m128i s2 = _mm_add_epi64(_mm256_castsi256_si128(sum), _mm256_extracti128_si256(sum, 1));
    hist_y[y] = static_cast<HistValue>(_mm_cvtsi128_si32(s2) + _mm_cvtsi128_si32(_mm_srli_si128(s2, 8)));
  }
}

#endif

void central(const ImageView& img, HistValue* hist_x, HistValue* hist_y) {
  const int w = img.width;
  const int h = img.height;
  alignas(32) std::uint16_t acc[kMaxImageWidth + 16] = {};
  for (int x = 0; x < w; ++x) hist_x[x] = 0;
#if defined(__SSE2__)
  const bool simd = w >= 18;
  CentralXAccumulator cx(simd ? w : 18);
#endif
  int pending = 0;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* r = img.data + static_cast<std::ptrdiff_t>(y) * img.stride;
#if defined(__SSE2__)
    if (simd) {
      cx.row(r, acc);
    } else {
      central_x_row_scalar(r, acc, w);
    }
#else
    central_x_row_scalar(r, acc, w);
#endif
    if (++pending == kCentralRowsPerFlush) {
      flush(acc, hist_x, w);
#if defined(__SSE2__)
      if (simd) cx.flush_tail(hist_x);
#endif
      pending = 0;
    }
    if (hist_y != nullptr) {
      hist_y[y] = (y == 0 || y == h - 1) ? 0 : central_y_row(r - img.stride, r + img.stride, w);
    }
  }
  flush(acc, hist_x, w);
#if defined(__SSE2__)
  if (simd) cx.flush_tail(hist_x);
#endif
  hist_x[0] = 0;
  hist_x[w - 1] = 0;
}

void sobel(const ImageView& img, HistValue* hist_x, HistValue* hist_y) {
  const int w = img.width;
  const int h = img.height;
  alignas(32) std::uint16_t acc[kMaxImageWidth] = {};
  for (int x = 0; x < w; ++x) hist_x[x] = 0;
  if (hist_y != nullptr) {
    hist_y[0] = 0;
    hist_y[h - 1] = 0;
  }
  int pending = 0;
  for (int y = 1; y < h - 1; ++y) {
    const std::uint8_t* __restrict r0 = img.data + static_cast<std::ptrdiff_t>(y - 1) * img.stride;
    const std::uint8_t* __restrict r1 = r0 + img.stride;
    const std::uint8_t* __restrict r2 = r1 + img.stride;
    // Vertical smoothing [1 2 1] and vertical difference, then the horizontal parts.
    alignas(32) std::int16_t vs[kMaxImageWidth];
    alignas(32) std::int16_t vd[kMaxImageWidth];
    for (int x = 0; x < w; ++x) {
      vs[x] = static_cast<std::int16_t>(r0[x] + 2 * r1[x] + r2[x]);
      vd[x] = static_cast<std::int16_t>(r2[x] - r0[x]);
    }
    HistValue sy = 0;
    for (int x = 1; x < w - 1; ++x) {
      const int gx = vs[x + 1] - vs[x - 1];
      const int gy = vd[x - 1] + 2 * vd[x] + vd[x + 1];
      acc[x] = static_cast<std::uint16_t>(acc[x] + (gx < 0 ? -gx : gx));
      sy += gy < 0 ? -gy : gy;
    }
    if (hist_y != nullptr) hist_y[y] = sy;
    if (++pending == kSobelRowsPerFlush) {
      flush(acc, hist_x, w);
      pending = 0;
    }
  }
  flush(acc, hist_x, w);
  hist_x[0] = 0;
  hist_x[w - 1] = 0;
}

}  // namespace

void edge_histograms(const ImageView& img, GradientKind kind, HistValue* hist_x, HistValue* hist_y) {
  if (kind == GradientKind::kSobel) {
    sobel(img, hist_x, hist_y);
    return;
  }
#if defined(EF_HAVE_AVX2_PATH)
  if (img.width >= 34 && detail::cpu_has_avx2_fma()) {
    central_avx2(img, hist_x, hist_y);
    return;
  }
#endif
  central(img, hist_x, hist_y);
}

void edge_histogram_x(const ImageView& img, GradientKind kind, HistValue* hist_x) {
  edge_histograms(img, kind, hist_x, nullptr);
}

namespace {

inline int at(const ImageView& img, int x, int y) {
  return img.data[static_cast<std::ptrdiff_t>(y) * img.stride + x];
}

// |gx| at an interior pixel (x in 1..w-2; for Sobel also y in 1..h-2).
inline int grad_x(const ImageView& img, GradientKind kind, int x, int y) {
  int g = at(img, x + 1, y) - at(img, x - 1, y);
  if (kind == GradientKind::kSobel) {
    g = 2 * g + (at(img, x + 1, y - 1) - at(img, x - 1, y - 1)) + (at(img, x + 1, y + 1) - at(img, x - 1, y + 1));
  }
  return g < 0 ? -g : g;
}

inline int grad_y(const ImageView& img, GradientKind kind, int x, int y) {
  int g = at(img, x, y + 1) - at(img, x, y - 1);
  if (kind == GradientKind::kSobel) {
    g = 2 * g + (at(img, x - 1, y + 1) - at(img, x - 1, y - 1)) + (at(img, x + 1, y + 1) - at(img, x + 1, y - 1));
  }
  return g < 0 ? -g : g;
}

}  // namespace

void edge_strips(const ImageView& img, GradientKind kind, int depth, int shift, std::uint16_t* top,
                 std::uint16_t* bottom, int sx, std::uint16_t* left, std::uint16_t* right, int sy) {
  const int w = img.width;
  const int h = img.height;
  const int r0 = kind == GradientKind::kSobel ? 1 : 0;  // first summed row of hist_x
  const int r1 = kind == GradientKind::kSobel ? h - 2 : h - 1;
  const int c0 = kind == GradientKind::kSobel ? 1 : 0;  // first summed column of hist_y
  const int c1 = kind == GradientKind::kSobel ? w - 2 : w - 1;
  std::int32_t run[kMaxImageWidth > kMaxImageHeight ? kMaxImageWidth : kMaxImageHeight];
  const auto rows = [&](std::uint16_t* out, int first, int step) {
    if (out == nullptr) return;
    for (int x = 0; x < w; ++x) run[x] = 0;
    for (int k = 1; k <= depth; ++k) {
      const int y = first + step * (k - 1);
      std::uint16_t* o = out + static_cast<std::ptrdiff_t>(k - 1) * sx;
      o[0] = 0;
      o[w - 1] = 0;
      if (kind == GradientKind::kCentralDifference) {
        // Contiguous row: a loop the compiler vectorises.
        const std::uint8_t* __restrict r = img.data + static_cast<std::ptrdiff_t>(y) * img.stride;
        for (int x = 1; x < w - 1; ++x) {
          run[x] += std::abs(static_cast<int>(r[x + 1]) - static_cast<int>(r[x - 1]));
          o[x] = static_cast<std::uint16_t>(run[x] >> shift);
        }
      } else {
        for (int x = 1; x < w - 1; ++x) {
          run[x] += grad_x(img, kind, x, y);
          o[x] = static_cast<std::uint16_t>(run[x] >> shift);
        }
      }
    }
  };
  const auto cols = [&](std::uint16_t* out, int first, int step) {
    if (out == nullptr) return;
    for (int k = 1; k <= depth; ++k) {
      std::uint16_t* o = out + static_cast<std::ptrdiff_t>(k - 1) * sy;
      o[0] = 0;
      o[h - 1] = 0;
    }
    // Row by row: the running sum over the first/last k columns of that row.
    for (int y = 1; y < h - 1; ++y) {
      std::int32_t acc = 0;
      for (int k = 1; k <= depth; ++k) {
        acc += grad_y(img, kind, first + step * (k - 1), y);
        out[static_cast<std::ptrdiff_t>(k - 1) * sy + y] = static_cast<std::uint16_t>(acc >> shift);
      }
    }
  };
  rows(top, r0, +1);
  rows(bottom, r1, -1);
  cols(left, c0, +1);
  cols(right, c1, -1);
}

namespace {

// Central-difference hist_x over rows [r0, r1) (edge_band_x): uint16 column sums (vectorise 16/32
// wide), flushed before they can overflow.
void central_band_x_scalar(const ImageView& img, int r0, int r1, HistValue* hist_x) {
  const int w = img.width;
  for (int x = 0; x < w; ++x) hist_x[x] = 0;
  alignas(32) std::uint16_t acc[kMaxImageWidth];
  for (int y0 = r0; y0 < r1; y0 += kCentralRowsPerFlush) {
    const int y1 = std::min(r1, y0 + kCentralRowsPerFlush);
    for (int x = 0; x < w; ++x) acc[x] = 0;
    for (int y = y0; y < y1; ++y) {
      const std::uint8_t* __restrict r = img.data + static_cast<std::ptrdiff_t>(y) * img.stride;
      for (int x = 1; x < w - 1; ++x) {
        const std::uint8_t a = r[x + 1];
        const std::uint8_t b = r[x - 1];
        acc[x] = static_cast<std::uint16_t>(acc[x] + static_cast<std::uint8_t>(a > b ? a - b : b - a));
      }
    }
    for (int x = 1; x < w - 1; ++x) hist_x[x] += acc[x];
  }
}

#if defined(EF_HAVE_AVX2_PATH)
// Central-difference hist_x over rows [r0, r1) (edge_band_x). Requires w >= 34.
__attribute__((target("avx2"))) void central_band_x_avx2(const ImageView& img, int r0, int r1, HistValue* hist_x) {
  const int w = img.width;
  for (int x = 0; x < w; ++x) hist_x[x] = 0;
  if (r0 >= r1) return;
  alignas(32) std::uint8_t m[32];
  for (int i = 0; i < 32; ++i) m[i] = 0xFF;
  int x = 1;
  for (; x + 32 <= w - 1; x += 32) central_avx2_block<false>(img, x, m, hist_x, r0, r1);
  if (x < w - 1) {
    const int x0 = w - 1 - 32;
    for (int i = 0; i < 32; ++i) m[i] = x0 + i >= x ? 0xFF : 0;
    central_avx2_block<true>(img, x0, m, hist_x, r0, r1);
  }
  hist_x[0] = 0;
  hist_x[w - 1] = 0;
}

#endif

void central_band_x(const ImageView& img, int r0, int r1, HistValue* hist_x) {
#if defined(EF_HAVE_AVX2_PATH)
  if (img.width >= 34 && detail::cpu_has_avx2_fma()) {
    central_band_x_avx2(img, r0, r1, hist_x);
    return;
  }
#endif
  central_band_x_scalar(img, r0, r1, hist_x);
}

}  // namespace

void edge_band_x(const ImageView& img, GradientKind kind, int r0, int r1, HistValue* out_x) {
  const int w = img.width;
  const int h = img.height;
  const bool sobel = kind == GradientKind::kSobel;
  const int lo = std::max(r0, sobel ? 1 : 0);
  const int hi = std::min(r1, sobel ? h - 1 : h);
  if (sobel) {
    for (int x = 0; x < w; ++x) out_x[x] = 0;
    for (int y = lo; y < hi; ++y) {
      for (int x = 1; x < w - 1; ++x) out_x[x] += grad_x(img, kind, x, y);
    }
    return;
  }
  central_band_x(img, lo, hi, out_x);
}

void edge_band_y(const ImageView& img, GradientKind kind, int c0, int c1, HistValue* out_y) {
  const int w = img.width;
  const int h = img.height;
  const bool sobel = kind == GradientKind::kSobel;
  const int lo = std::max(c0, sobel ? 1 : 0);
  const int hi = std::min(c1, sobel ? w - 1 : w);
  out_y[0] = 0;
  out_y[h - 1] = 0;
#if defined(__SSE2__)
  if (!sobel && w >= 16 && lo < hi) {
    // psadbw over 16-column chunks of [lo, hi) (exact integer sums, as the scalar loop); the
    // last chunk is loaded inside the row (at hi - 16, or 0) with the lanes outside the
    // remaining columns masked. Masks and chunk bounds are the same for every row.
    const int full_end = lo + 16 * ((hi - lo) / 16);
    const bool has_tail = full_end < hi;
    const int tail_x0 = hi >= 16 ? hi - 16 : 0;
    const __m128i lane = _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m128i tail_mask =
        _mm_and_si128(_mm_cmpgt_epi8(lane, _mm_set1_epi8(static_cast<char>(full_end - tail_x0 - 1))),
                      _mm_cmpgt_epi8(_mm_set1_epi8(static_cast<char>(hi - tail_x0)), lane));
    for (int y = 1; y < h - 1; ++y) {
      const std::uint8_t* up = img.data + static_cast<std::ptrdiff_t>(y - 1) * img.stride;
      const std::uint8_t* dn = up + 2 * static_cast<std::ptrdiff_t>(img.stride);
      __m128i sum = _mm_setzero_si128();
      for (int x = lo; x < full_end; x += 16) {
        sum = _mm_add_epi64(sum, _mm_sad_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(up + x)),
                                              _mm_loadu_si128(reinterpret_cast<const __m128i*>(dn + x))));
      }
      if (has_tail) {
        const __m128i a = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(up + tail_x0)), tail_mask);
        const __m128i b = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(dn + tail_x0)), tail_mask);
        sum = _mm_add_epi64(sum, _mm_sad_epu8(a, b));
      }
      out_y[y] = static_cast<HistValue>(_mm_cvtsi128_si32(sum) + _mm_cvtsi128_si32(_mm_srli_si128(sum, 8)));
    }
    return;
  }
#endif
  for (int y = 1; y < h - 1; ++y) {
    HistValue acc = 0;
    if (!sobel) {
      const std::uint8_t* __restrict up = img.data + static_cast<std::ptrdiff_t>(y - 1) * img.stride;
      const std::uint8_t* __restrict dn = up + 2 * static_cast<std::ptrdiff_t>(img.stride);
      for (int x = lo; x < hi; ++x) acc += std::abs(static_cast<int>(dn[x]) - static_cast<int>(up[x]));
    } else {
      for (int x = lo; x < hi; ++x) acc += grad_y(img, kind, x, y);
    }
    out_y[y] = acc;
  }
}

void edge_band(const ImageView& img, GradientKind kind, Axis axis, int l0, int l1, HistValue* out) {
  if (axis == Axis::kX) {
    edge_band_x(img, kind, l0, l1, out);
  } else {
    edge_band_y(img, kind, l0, l1, out);
  }
}

}  // namespace edgeflight::edgeflow
