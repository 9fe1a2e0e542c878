#include "edgeflow/matching.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

#include "edgeflow/histogram.hpp"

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
  alignas(32) HistValue curp[kMaxImageWidth + 8];
  for (int i = 0; i < length; ++i) curp[i] = cur[i];
  for (int i = length; i < length + 8; ++i) curp[i] = 0;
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
