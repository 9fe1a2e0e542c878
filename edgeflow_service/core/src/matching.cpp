#include "edgeflow/matching.hpp"

#include <algorithm>
#include <cstdlib>

namespace edgeflight::edgeflow {

float subpixel_offset(std::int64_t c_minus, std::int64_t c_zero, std::int64_t c_plus, SubpixelMethod method) {
  double offset = 0.0;
  if (method == SubpixelMethod::kEquiangular) {
    const std::int64_t slope = std::max(c_minus, c_plus) - c_zero;
    if (slope <= 0) return 0.f;
    offset = static_cast<double>(c_minus - c_plus) / (2.0 * static_cast<double>(slope));
  } else {
    const std::int64_t curvature = c_minus - 2 * c_zero + c_plus;
    if (curvature <= 0) return 0.f;
    offset = static_cast<double>(c_minus - c_plus) / (2.0 * static_cast<double>(curvature));
  }
  return static_cast<float>(std::clamp(offset, -0.5, 0.5));
}

namespace {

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
  if (w < 0 || d < 0 || d > kMaxSearch) return 0;
  const int x_lo = std::max(w, w + d - c);
  const int x_hi = std::min(length - 1 - w, length - 1 - w - d - c);
  if (x_lo > x_hi) return 0;

  const int n_shift = 2 * d + 1;
  alignas(32) std::int32_t cost[2 * kMaxSearch + 1];
  // Costs at the first position directly; later positions slide the window by one bin, which
  // updates all 2D+1 costs with two absolute differences each (vectorises across s).
  for (int j = 0; j < n_shift; ++j) {
    const HistValue* q = cur + (x_lo + c + j - d);
    std::int32_t sum = 0;
    for (int k = -w; k <= w; ++k) sum += std::abs(prev[x_lo + k] - q[k]);
    cost[j] = sum;
  }
  int count = 0;
  for (int x = x_lo; x <= x_hi; ++x) {
    if (x > x_lo) {
      const HistValue add = prev[x + w];
      const HistValue sub = prev[x - w - 1];
      const HistValue* __restrict qa = cur + (x + w + c - d);
      const HistValue* __restrict qs = cur + (x - w - 1 + c - d);
      for (int j = 0; j < n_shift; ++j) {
        cost[j] += std::abs(add - qa[j]) - std::abs(sub - qs[j]);
      }
    }
    std::int32_t min_cost = cost[0];
    std::int64_t sum = 0;
    for (int j = 0; j < n_shift; ++j) {
      min_cost = std::min(min_cost, cost[j]);
      sum += cost[j];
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
      const double mean = static_cast<double>(sum) / n_shift;
      contrast[x] = static_cast<float>((mean - min_cost) / mean);
    }
  }
  return count;
}

}  // namespace edgeflight::edgeflow
