// Gauss-Newton refinement of the fitted displacement line on the histograms themselves.
//
// The SAD minimum of two histograms is V-shaped, so interpolating it (parabola or V) is biased
// toward whole pixels ("pixel locking"); at horizon n = 1 that bias is the whole sub-pixel error.
// Starting from the line fit d(x) = centre + slope * (x - x_c), this minimises
//   E(centre, slope) = sum_{x valid} (cur(x + d(x)) - prev(x))^2
// with cur sampled by Catmull-Rom interpolation (value and derivative), `iterations` Gauss-Newton
// steps. Stops (keeping the last accepted line) when the normal equations are singular or a step
// would move the centre >= 1 px from the start (the SAD estimate is already within +-0.5 px).
// Returns the refined line (count / rms_residual of the input are kept).
#pragma once

#include <cstdint>

#include "edgeflight/edgeflow/line_fit.hpp"
#include "edgeflight/edgeflow/types.hpp"

namespace edgeflight::edgeflow {

LineFit refine_line(const HistValue* prev, const HistValue* cur, int length, const std::uint8_t* valid,
                    const LineFit& start, int iterations = 1);

}  // namespace edgeflight::edgeflow
