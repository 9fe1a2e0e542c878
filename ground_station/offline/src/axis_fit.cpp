#include "edgeflight/offline/axis_fit.hpp"

#include <array>
#include <cmath>

namespace edgeflight::offline {
namespace {

void add_pairs(const MethodResult& m, const std::vector<std::uint8_t>& gt_ok, const std::vector<double>& a,
               const std::vector<double>& b, std::vector<std::array<double, 2>>& est, std::vector<std::array<double, 2>>& ref) {
  for (std::size_t k = 0; k < m.valid.size(); ++k) {
    if (!m.valid[k] || !gt_ok[k]) continue;
    est.push_back({m.vx[k], m.vy[k]});
    ref.push_back({a[k], b[k]});
  }
}

}  // namespace

TakeAxisFit fit_take_axes(const std::vector<const MethodResult*>& methods, const std::vector<std::uint8_t>& truth_valid,
                          const std::vector<double>& vX, const std::vector<double>& vZ, const std::vector<double>& yaw) {
  TakeAxisFit out;
  out.method_angle_rad.assign(methods.size(), 0.0);
  const std::size_t n = truth_valid.size();
  double best_res = INFINITY;
  for (int sign : {1, 0, -1}) {
    std::vector<double> a(n), b(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto hv = heading_frame(vX[i], vZ[i], yaw[i], sign);
      a[i] = hv[0];
      b[i] = hv[1];
    }
    std::vector<std::array<double, 2>> est, ref;
    std::vector<std::vector<std::array<double, 2>>> est_m(methods.size()), ref_m(methods.size());
    for (std::size_t j = 0; j < methods.size(); ++j) {
      add_pairs(*methods[j], truth_valid, a, b, est_m[j], ref_m[j]);
      est.insert(est.end(), est_m[j].begin(), est_m[j].end());
      ref.insert(ref.end(), ref_m[j].begin(), ref_m[j].end());
    }
    const dataset::AxisMapping m = dataset::fit_axis_mapping(est, ref);
    if (m.samples > 0 && m.residual_rms < best_res) {
      best_res = m.residual_rms;
      out.mapping = m;
      out.yaw_sign = sign;
      for (std::size_t j = 0; j < methods.size(); ++j) {
        out.method_angle_rad[j] = dataset::fit_axis_mapping(est_m[j], ref_m[j]).angle_rad;
      }
    }
  }
  return out;
}

bool interval_truth(const dataset::OptiTrackTrack& track, double t0_s, double t1_s, IntervalTruth& out) {
  dataset::Vec3d v, rpy;
  if (!track.mean_velocity(t0_s, t1_s, v) || !track.attitude_at(0.5 * (t0_s + t1_s), rpy)) return false;
  out = {v.x, v.z, rpy.z};
  return true;
}

}  // namespace edgeflight::offline
