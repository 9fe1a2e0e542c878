#include "edgeflight/offline/filtered.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "edgeflight/config/yaml.hpp"
#include "edgeflight/controller/controller.hpp"
#include "edgeflight/geometry/horizon_rotation.hpp"

namespace edgeflight::offline {
namespace {

float finite_or_zero(float v) { return std::isfinite(v) ? v : 0.f; }

// controller_service's file layout: everything under `controller:`.
struct ControllerFile {
  controller::ControllerConfig& core;
  template <class V>
  void visit(V& v) {
    v.group("controller", [&] { core.visit(v); });
  }
};

}  // namespace

std::vector<GyroSample> derived_gyro(const dataset::OptiTrackTrack& track, const DerivedGyroOptions& options) {
  std::vector<GyroSample> out;
  for (const dataset::DerivedRate& r : dataset::derived_body_rates(track, options)) {
    out.push_back({r.t_s, Eigen::Vector3d(r.w_B_rad_s.x, r.w_B_rad_s.y, r.w_B_rad_s.z)});
  }
  return out;
}

FrameMeasurement edgeflow_measurement(const edgeflow::FlowResult& r, bool processed) {
  FrameMeasurement m;
  if (!processed) return m;
  switch (r.status) {
    case edgeflow::Status::kNullImage:
    case edgeflow::Status::kBadSize:
    case edgeflow::Status::kBadStamp:
      return m;
    case edgeflow::Status::kFirstFrame:
    case edgeflow::Status::kSizeChanged:
      m.kind = FrameMeasurement::Kind::kRestart;
      return m;
    case edgeflow::Status::kOk:
    case edgeflow::Status::kNoFlow:
      break;
  }
  m.kind = FrameMeasurement::Kind::kResult;
  controller::FlowInput& f = m.flow;
  f.flow_x_px = r.flow_x_valid ? finite_or_zero(r.flow_x_px) : 0.f;
  f.flow_y_px = r.flow_y_valid ? finite_or_zero(r.flow_y_px) : 0.f;
  f.div_x = r.flow_x_valid ? finite_or_zero(r.div_x) : 0.f;
  f.div_y = r.flow_y_valid ? finite_or_zero(r.div_y) : 0.f;
  f.height_valid = r.height_valid && std::isfinite(r.height_m);
  f.height_m = f.height_valid ? r.height_m : 0.f;
  f.quality_x = r.flow_x_valid ? finite_or_zero(r.quality_x) : 0.f;
  f.quality_y = r.flow_y_valid ? finite_or_zero(r.quality_y) : 0.f;
  f.horizon_x = static_cast<std::uint16_t>(r.horizon_x);
  f.horizon_y = static_cast<std::uint16_t>(r.horizon_y);
  f.dt_s = static_cast<float>(r.dt_s);
  return m;
}

FrameMeasurement mean_flow_measurement(bool valid, double flow_x_px, double flow_y_px, double height_m, double dt_s) {
  FrameMeasurement m;
  m.kind = FrameMeasurement::Kind::kResult;
  controller::FlowInput& f = m.flow;
  const bool ok = valid && std::isfinite(flow_x_px) && std::isfinite(flow_y_px);
  f.flow_x_px = ok ? static_cast<float>(flow_x_px) : 0.f;
  f.flow_y_px = ok ? static_cast<float>(flow_y_px) : 0.f;
  f.quality_x = f.quality_y = ok ? 1.f : 0.f;
  f.height_valid = std::isfinite(height_m);
  f.height_m = f.height_valid ? static_cast<float>(height_m) : 0.f;
  f.horizon_x = f.horizon_y = 1;
  f.dt_s = static_cast<float>(dt_s);
  return m;
}

FilteredSeries run_filtered(const std::vector<double>& t_s, const std::vector<FrameMeasurement>& frames,
                            const std::vector<GyroSample>& gyro, const FilteredOptions& options) {
  const std::size_t n = std::min(t_s.size(), frames.size());
  FilteredSeries out;
  out.vx.assign(n, 0.0);
  out.vy.assign(n, 0.0);
  out.valid.assign(n, 0);
  out.published.assign(n, 0);
  controller::Controller ctl(options.controller);  // validates
  geometry::GyroIntegrator ring(options.gyro);
  int longest = 1;
  for (const FrameMeasurement& m : frames) longest = std::max({longest, m.flow.horizon_x, m.flow.horizon_y});
  geometry::FrameStamps stamps(longest + 1);

  // Sensor stamps [ns] on one clock from the earliest recorded instant, as the player stamps them
  // (start + round((t - t0) * 1e9)); the controller only compares them with each other.
  double t0 = gyro.empty() ? INFINITY : gyro.front().t_s;
  for (std::size_t i = 0; i < n; ++i) {
    if (frames[i].kind != FrameMeasurement::Kind::kNone && std::isfinite(t_s[i])) t0 = std::min(t0, t_s[i]);
  }
  constexpr std::uint64_t kStartNs = 1'000'000'000ull;
  const auto ns = [&](double t) { return kStartNs + static_cast<std::uint64_t>(std::llround((t - t0) * 1e9)); };

  const Eigen::Matrix3d R_CB = ctl.camera().R_BC().transpose();
  std::size_t next_gyro = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const FrameMeasurement& m = frames[i];
    if (m.kind == FrameMeasurement::Kind::kNone || !std::isfinite(t_s[i])) continue;
    const std::uint64_t t_ns = ns(t_s[i]);
    // edgeflow_service handles a frame once the IMU has reached its stamp.
    while (next_gyro < gyro.size() && (ring.size() == 0 || ring.newest_stamp_ns() < t_ns)) {
      ring.push(ns(gyro[next_gyro].t_s), gyro[next_gyro].w_B_rad_s);
      ++next_gyro;
    }
    if (m.kind == FrameMeasurement::Kind::kRestart) stamps.clear();
    stamps.push(t_ns);
    if (m.kind == FrameMeasurement::Kind::kRestart) continue;

    controller::FlowInput f = m.flow;
    f.source_stamp_ns = t_ns;
    const geometry::HorizonRotation rot = geometry::rotation_over_horizons(ring, stamps, f.horizon_x, f.horizon_y);
    f.rotation.valid = rot.valid;
    if (rot.valid) {
      f.rotation.dtheta_x_B_rad = rot.dtheta_x_B_rad;
      f.rotation.dtheta_y_B_rad = rot.dtheta_y_B_rad;
      f.rotation.w_B_rad_s = rot.w_B_rad_s;
      ++out.rotation_valid;
    }
    if (ctl.on_flow(f, t_ns) != controller::InputStatus::kAccepted) continue;
    ++out.results;
    // Published after every accepted result, valid or not (an axis never measured reads 0).
    const controller::VelocityEstimate& e = ctl.estimate();
    const Eigen::Vector3d v_C = R_CB * e.v_B_m_s;
    out.vx[i] = v_C.x();
    out.vy[i] = v_C.y();
    out.published[i] = 1;
    out.valid[i] = e.valid ? 1 : 0;
    if (e.valid) ++out.estimates_valid;
  }
  out.counters = ctl.counters();
  return out;
}

void apply_controller_config_text(const std::string& text, const std::string& origin,
                                  controller::ControllerConfig& config) {
  YAML::Node root = config::parse_yaml(text, origin);
  // The node's publication rates change nothing in the estimate; a controller_service file may
  // carry them.
  if (root.IsMap() && root["controller"] && root["controller"].IsMap()) root["controller"].remove("node");
  controller::ControllerConfig c = config;
  config::YamlLoader loader(root, origin);
  ControllerFile file{c};
  file.visit(loader);
  loader.reject_unknown();
  config::validate(c, "controller");
  config = c;
}

void apply_controller_config_file(const std::string& path, controller::ControllerConfig& config) {
  apply_controller_config_text(config::read_file(path), path, config);
}

}  // namespace edgeflight::offline
