// Local SAD matching of two 1-D edge histograms (paper Sec. II-A).
//
//   cost_x(s) = sum_{k=-W..W} |prev[x+k] - cur[x+c+s+k]|,  s = -D..D,  c = search centre
// The window is anchored on the EARLIER histogram `prev`. Displacement at x = c + argmin_s cost
// (ties resolved to the smallest |s|, then -s before +s), positive = content moved toward +x. A position is valid
// only where the window and the whole search fit inside [0, length-1]:
//   x-W >= 0, x+W <= L-1, x+c-D-W >= 0, x+c+D+W <= L-1.
// Sub-pixel: offset from the minimum and its two neighbours (when the minimum is not at +-D).
#pragma once

#include <cstdint>

#include "edgeflight/edgeflow/types.hpp"

namespace edgeflight::edgeflow {

struct MatchParams {
  int half_window = 9;  // W
  int search = 10;      // D (<= kMaxSearch)
  int centre = 0;       // c: integer search centre (de-rotation offset over the horizon)
  bool subpixel = true;
  SubpixelMethod method = SubpixelMethod::kParabola;
};

// Sub-pixel offset in [-0.5, 0.5] of the true minimum from the integer minimum, given the costs
// at s-1, s and s+1. 0 when the costs are flat.
// Inline: it runs once per matched position. Differences are exact in int64; one float division.
inline float subpixel_offset(std::int64_t c_minus, std::int64_t c_zero, std::int64_t c_plus, SubpixelMethod method) {
  std::int64_t denom = 0;
  if (method == SubpixelMethod::kEquiangular) {
    denom = 2 * ((c_minus > c_plus ? c_minus : c_plus) - c_zero);
  } else {
    denom = 2 * (c_minus - 2 * c_zero + c_plus);
  }
  if (denom <= 0) return 0.f;
  const float offset = static_cast<float>(c_minus - c_plus) / static_cast<float>(denom);
  return offset < -0.5f ? -0.5f : (offset > 0.5f ? 0.5f : offset);
}

// Fills displacement[0..length-1] (0 where invalid), valid[0..length-1] (0/1) and, if non-null,
// contrast[0..length-1] = (mean cost - min cost) / mean cost in [0, 1] (0 where invalid).
// Returns the number of valid positions (0 if length > kMaxImageWidth). No allocation.
int match_local(const HistValue* prev, const HistValue* cur, int length, const MatchParams& params,
                float* displacement, std::uint8_t* valid, float* contrast);

}  // namespace edgeflight::edgeflow
