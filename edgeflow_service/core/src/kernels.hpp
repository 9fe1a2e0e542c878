// Small per-update kernels of the EdgeFlow update (internal header). Each is one function whose
// vectorised and scalar versions sit together in kernels.cpp (AVX2 clones chosen at run time,
// SSE2 with the scalar remainder in the same lane order), so every version gives identical results.
#pragma once

#include <cstdint>

#include "edgeflight/edgeflow/types.hpp"

namespace edgeflight::edgeflow::detail {

// int32 histogram -> uint16 ring entry: out[i] = h[i] >> shift (fits by construction).
void narrow_hist(const HistValue* h, int length, int shift, std::uint16_t* out);

// The two compared ring histograms widened to int32 (prev_out, cur_out); returns the sum of the
// full-precision current histogram `full` (int32: at most 640 bins of <= 480 * 1020 (Sobel) =
// 3.1e8 < 2^31).
std::int32_t widen_pair(const std::uint16_t* prev, const std::uint16_t* cur, const HistValue* full, int length,
                        HistValue* prev_out, HistValue* cur_out);

// Sum of v[x] over valid[x] != 0 as four float partial sums (lane x % 4), added pairwise in double.
double masked_sum4(const float* v, const std::uint8_t* valid, int length);

}  // namespace edgeflight::edgeflow::detail
