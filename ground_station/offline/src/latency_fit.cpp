#include "edgeflight/offline/latency_fit.hpp"

#include <cmath>

#include "edgeflight/offline/eval.hpp"

namespace edgeflight::offline {

LatencyFit fit_frame_latency(const dataset::Sequence& seq, const dataset::OptiTrackTrack& track, FlowRunOptions flow,
                             const dataset::AxisMapping& mapping, int yaw_sign, const LatencyFitOptions& options) {
  flow.config.adaptive_horizon = false;
  FlowRunStats stats;
  const std::vector<FlowRow> rows = run_flow(seq, flow, stats);
  struct Pair {
    double t0, t1, ex, ey;
  };
  std::vector<Pair> pairs;
  long prev = -1;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].processed) continue;
    if (prev >= 0 && rows[i].vx_valid && rows[i].vy_valid) {
      pairs.push_back({rows[static_cast<std::size_t>(prev)].t_s, rows[i].t_s, rows[i].vx_m_s, rows[i].vy_m_s});
    }
    prev = static_cast<long>(i);
  }
  const int steps = static_cast<int>(std::floor((options.max_s - options.min_s) / options.step_s + 1e-9)) + 1;
  // Truth for every pair at every lag; a pair counts only where it exists at all of them.
  std::vector<double> gx(pairs.size() * static_cast<std::size_t>(steps)), gy(gx.size());
  std::vector<std::uint8_t> ok(pairs.size(), 1);
  for (int s = 0; s < steps; ++s) {
    const double lag = options.min_s + s * options.step_s;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      dataset::Vec3d v, rpy;
      const double t0 = pairs[k].t0 - lag, t1 = pairs[k].t1 - lag;
      const std::size_t j = k * static_cast<std::size_t>(steps) + static_cast<std::size_t>(s);
      if (!ok[k] || !track.mean_velocity(t0, t1, v) || !track.attitude_at(0.5 * (t0 + t1), rpy)) {
        ok[k] = 0;
        continue;
      }
      const auto hv = heading_frame(v.x, v.z, rpy.z, yaw_sign);
      mapping.apply(hv[0], hv[1], gx[j], gy[j]);
    }
  }
  LatencyFit fit;
  for (std::uint8_t o : ok) fit.frames += o;
  if (fit.frames < 20) return fit;
  double best = -2.0;
  for (int s = 0; s < steps; ++s) {
    double eg = 0.0, ee = 0.0, gg = 0.0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (!ok[k]) continue;
      const std::size_t j = k * static_cast<std::size_t>(steps) + static_cast<std::size_t>(s);
      eg += pairs[k].ex * gx[j] + pairs[k].ey * gy[j];
      ee += pairs[k].ex * pairs[k].ex + pairs[k].ey * pairs[k].ey;
      gg += gx[j] * gx[j] + gy[j] * gy[j];
    }
    const double c = ee > 0.0 && gg > 0.0 ? eg / std::sqrt(ee * gg) : 0.0;
    const double lag = options.min_s + s * options.step_s;
    if (std::abs(lag) < 0.5 * options.step_s) fit.correlation_at_zero = c;
    if (c > best) {
      best = c;
      fit.latency_s = lag;
    }
  }
  fit.correlation = best;
  fit.valid = true;
  return fit;
}

}  // namespace edgeflight::offline
