#include "edgeflight/edgeflow/horizon.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::edgeflow {

int choose_horizon(const HorizonInput& in) {
  const int n_max = std::max(1, std::min(in.horizon_max, in.available));
  if (!in.own_valid || !std::isfinite(in.own_flow_px)) return 1;
  int n = n_max;
  const double own = std::abs(static_cast<double>(in.own_flow_px));
  if (own * n_max > 1.0) n = static_cast<int>(std::ceil(1.0 / own));
  if (in.cross_axis_fraction > 0.f && in.other_valid && std::isfinite(in.other_flow_px)) {
    const double other = std::abs(static_cast<double>(in.other_flow_px));
    const double budget = static_cast<double>(in.cross_axis_fraction) * in.other_extent_px;
    if (other * n > budget) n = static_cast<int>(std::floor(budget / other));
  }
  return std::clamp(n, 1, n_max);
}

}  // namespace edgeflight::edgeflow
