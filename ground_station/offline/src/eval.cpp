#include "edgeflight/offline/eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/dataset/stereoboard.hpp"
#include "edgeflight/offline/axis_fit.hpp"
#include "edgeflight/offline/flow_run.hpp"
#include "edgeflight/offline/metrics.hpp"

#ifdef EF_HAVE_BASELINES
#include "edgeflight/baselines/optical_flow.hpp"
#endif

namespace edgeflight::offline {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

AxisMetrics metrics_on(const std::vector<double>& ex, const std::vector<double>& ey, const std::vector<double>& gx,
                       const std::vector<double>& gy) {
  AxisMetrics m;
  m.mse_x = mse(ex, gx);
  m.mse_y = mse(ey, gy);
  m.nmxm_x = nmxm(ex, gx);
  m.nmxm_y = nmxm(ey, gy);
  return m;
}

void collect(const TakeResult& t, const MethodResult& m, std::vector<double>& ex, std::vector<double>& ey,
             std::vector<double>& gx, std::vector<double>& gy) {
  for (std::size_t k = 0; k < t.common.size(); ++k) {
    if (!t.common[k]) continue;
    ex.push_back(m.vx[k]);
    ey.push_back(m.vy[k]);
    gx.push_back(t.gt_x[k]);
    gy.push_back(t.gt_y[k]);
  }
}

// EdgeFlow (with `config`) over the sequence: per-frame velocities where both axes are valid.
MethodResult run_edgeflow(const dataset::Sequence& seq, const edgeflow::Config& config, const char* name,
                          std::vector<FlowRow>& rows) {
  FlowRunOptions fo;
  fo.config = config;
  FlowRunStats st;
  rows = run_flow(seq, fo, st);
  const std::size_t n = rows.size();
  MethodResult m;
  m.name = name;
  m.vx.assign(n, 0.0);
  m.vy.assign(n, 0.0);
  m.valid.assign(n, 0);
  m.mean_compute_us = st.mean_compute_us;
  for (std::size_t i = 0; i < n; ++i) {
    if (rows[i].vx_valid && rows[i].vy_valid) {
      m.vx[i] = rows[i].vx_m_s;
      m.vy[i] = rows[i].vy_m_s;
      m.valid[i] = 1;
      ++m.frames_valid;
    }
  }
  return m;
}

void take_filtered(MethodResult& m, const char* name, const FilteredSeries& f) {
  m.name = name;
  m.vx = f.vx;
  m.vy = f.vy;
  m.valid = f.published;  // scored as published, valid or not (eval prints how often it was valid)
  m.frames_valid = f.results;
}

}  // namespace

bool lk_available() {
#ifdef EF_HAVE_BASELINES
  return true;
#else
  return false;
#endif
}

std::array<double, 2> heading_frame(double vX, double vZ, double yaw_rad, int sign) {
  const double a = sign * yaw_rad;
  return {std::cos(a) * vX - std::sin(a) * vZ, std::sin(a) * vX + std::cos(a) * vZ};
}

std::string take_name(const std::string& dir) {
  const std::filesystem::path p = std::filesystem::path(dir).lexically_normal();
  const std::string name = p.filename().string();
  return name.empty() ? p.parent_path().filename().string() : name;
}

TakeResult evaluate_take(const std::string& dir, const EvalOptions& options) {
  TakeResult out;
  out.dir = dir;
  out.name = take_name(dir);
  dataset::Sequence seq;
  std::string err;
  if (!dataset::open_sequence(dir, options.sequence, seq, err)) throw std::runtime_error(err);
  if (!seq.stereo()) throw std::runtime_error(dir + ": eval needs a stereo sequence (stereo-board layout)");
  if (seq.optitrack_path.empty()) throw std::runtime_error(dir + ": no position.dat (OptiTrack ground truth)");
  dataset::OptiTrackTrack track;
  if (!dataset::read_optitrack(seq.optitrack_path, options.optitrack, track, err)) throw std::runtime_error(err);

  const std::size_t n = seq.frames.size();
  out.t_s.resize(n);
  out.gt_height_m.assign(n, NAN);
  for (std::size_t i = 0; i < n; ++i) {
    out.t_s[i] = seq.frames[i].stamp_s;
    dataset::Vec3d p;
    if (track.position_at(out.t_s[i], p)) out.gt_height_m[i] = p.y;
  }

  // EdgeFlow with its own stereo height: the given board offset, or one calibrated on this take
  // from OptiTrack height.
  FlowRunOptions fo;
  fo.config = options.config;
  out.calibration_frames = 0;
  // A calibration window: only its frames calibrate, only the frames after it are scored.
  const double window_end_s = options.calibration_window_s > 0.0 && n > 0 ? out.t_s[0] + options.calibration_window_s : -INFINITY;
  out.scored_from_s = window_end_s;
  const auto calibrates = [&](std::size_t i) { return options.calibration_window_s <= 0.0 || out.t_s[i] < window_end_s; };
  if (options.disparity_offset_px) {
    out.disparity_offset_px = *options.disparity_offset_px;
  } else {
    std::vector<double> cal_heights = out.gt_height_m;
    for (std::size_t i = 0; i < n; ++i) {
      if (!calibrates(i)) cal_heights[i] = NAN;
    }
    const CalibrationResult cal = calibrate_from_heights(seq, fo.config, cal_heights);
    if (!cal.valid) {
      throw std::runtime_error(dir + ": disparity-offset calibration failed (no valid stereo match" +
                               (options.calibration_window_s > 0.0
                                    ? " at an OptiTrack height in [0.3, 5] m in the calibration window at the start)"
                                    : std::string(")")));
    }
    out.disparity_offset_px = cal.offset_px;
    out.calibration_frames = cal.used;
  }
  fo.config.disparity_offset_px = out.disparity_offset_px;
  std::vector<FlowRow> rows;
  out.edgeflow = run_edgeflow(seq, fo.config, "EdgeFlow", rows);
  int width = 0, height = 0;
  if (!sequence_image_size(seq, width, height, err)) throw std::runtime_error(err);
  out.ef_height_m.assign(n, NAN);
  for (std::size_t i = 0; i < n; ++i) {
    const FlowRow& r = rows[i];
    if (r.processed && r.result.height_valid) out.ef_height_m[i] = r.result.height_m;
  }
  if (options.paper_config) {
    // The same board offset; the paper's method on the same frames (its frame flags are the same).
    edgeflow::Config pc = *options.paper_config;
    pc.disparity_offset_px = out.disparity_offset_px;
    std::vector<FlowRow> paper_rows;
    out.paper = run_edgeflow(seq, pc, "Paper", paper_rows);
    out.have_paper = true;
  }

  // Ground truth over each processed frame's interval, and LK on the same frame pairs.
  std::vector<double> wX(n, 0.0), wZ(n, 0.0), yaw(n, 0.0);
  out.gt_valid.assign(n, 0);
  out.have_lk = options.run_lk && lk_available();
  out.lk.name = "Lucas-Kanade";
  out.lk.vx.assign(n, 0.0);
  out.lk.vy.assign(n, 0.0);
  out.lk.valid.assign(n, 0);
  std::vector<FrameMeasurement> lk_in(n);  // LK's flows for the filtered row
  dataset::StereoFrame prev_frame, cur_frame;
  long prev = -1;
  double lk_time = 0.0;
  int lk_runs = 0;
#ifdef EF_HAVE_BASELINES
  baselines::LucasKanade lk;  // OpenCV's default parameters (LkParams)
#endif
  for (std::size_t i = 0; i < n; ++i) {
    if (!rows[i].processed) continue;
    const bool loaded = !out.have_lk || dataset::load_frame(seq, i, cur_frame, err, width, height);
    if (prev >= 0 && loaded) {
      const double t0 = out.t_s[static_cast<std::size_t>(prev)], t1 = out.t_s[i];
      dataset::Vec3d v, rpy;
      if (track.mean_velocity(t0, t1, v) && track.attitude_at(0.5 * (t0 + t1), rpy)) {
        wX[i] = v.x;
        wZ[i] = v.z;
        yaw[i] = rpy.z;
        out.gt_valid[i] = 1;
      }
#ifdef EF_HAVE_BASELINES
      if (out.have_lk) {
        const auto c0 = std::chrono::steady_clock::now();
        const baselines::MeanFlow f = lk.track(prev_frame.left.pixels.data(), cur_frame.left.pixels.data(), width, height);
        lk_time += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - c0).count();
        ++lk_runs;
        const double h = out.gt_height_m[i];
        if (f.valid && std::isfinite(h)) {
          out.lk.vx[i] = geometry::velocity_from_flow(f.flow_x_px, h, fo.config.fov_x_rad, width, t1 - t0);
          out.lk.vy[i] = geometry::velocity_from_flow(f.flow_y_px, h, fo.config.fov_y_rad, height, t1 - t0);
          out.lk.valid[i] = 1;
          ++out.lk.frames_valid;
        }
        lk_in[i] = mean_flow_measurement(f.valid, f.flow_x_px, f.flow_y_px, h, t1 - t0);
      }
#endif
    }
    if (loaded && prev < 0) lk_in[i].kind = FrameMeasurement::Kind::kRestart;
    if (loaded) {
      std::swap(prev_frame, cur_frame);
      prev = static_cast<long>(i);
    } else {
      prev = -1;  // corrupt frame: the next pair starts after it
    }
  }
  out.lk.mean_compute_us = lk_runs > 0 ? lk_time / lk_runs : 0.0;

  // The product's filtered velocity of both methods, with the dataset's derived gyro.
  const std::vector<GyroSample> gyro = derived_gyro(track, options.filtered.derived);
  std::vector<FrameMeasurement> ef_in(n);
  for (std::size_t i = 0; i < n; ++i) ef_in[i] = edgeflow_measurement(rows[i].result, rows[i].processed);
  out.ef_filter_run = run_filtered(out.t_s, ef_in, gyro, options.filtered);
  take_filtered(out.edgeflow_filtered, "EdgeFlow filtered", out.ef_filter_run);
  if (out.have_lk) out.lk_filter_run = run_filtered(out.t_s, lk_in, gyro, options.filtered);
  take_filtered(out.lk_filtered, "LK filtered", out.lk_filter_run);

  // Image-axis mapping: heading convention (yaw sign) and 2x2 orthogonal map fitted on the
  // calibration frames of all raw methods together (no method gets a mapping tuned to itself
  // alone), unless it was calibrated elsewhere (then this take's fit is only printed).
  std::vector<std::uint8_t> fit_ok = out.gt_valid;  // frames the mapping may be fitted on
  for (std::size_t i = 0; i < n; ++i) fit_ok[i] = fit_ok[i] && calibrates(i);
  std::vector<const MethodResult*> fitted{&out.edgeflow};
  if (out.have_lk) fitted.push_back(&out.lk);
  if (out.have_paper) fitted.push_back(&out.paper);
  const TakeAxisFit fit = fit_take_axes(fitted, fit_ok, wX, wZ, yaw);
  out.mapping = options.mapping ? options.mapping->mapping : fit.mapping;
  out.yaw_sign = options.mapping ? options.mapping->yaw_sign : fit.yaw_sign;
  out.ef_mapping_angle_deg = fit.method_angle_rad[0] * kRadToDeg;
  out.lk_mapping_angle_deg = out.have_lk ? fit.method_angle_rad[1] * kRadToDeg : NAN;
  if (options.fit_latency) out.latency = fit_frame_latency(seq, track, fo, out.mapping, out.yaw_sign);
  out.gt_x.assign(n, 0.0);
  out.gt_y.assign(n, 0.0);
  out.common.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!out.gt_valid[i]) continue;
    const auto hv = heading_frame(wX[i], wZ[i], yaw[i], out.yaw_sign);
    out.mapping.apply(hv[0], hv[1], out.gt_x[i], out.gt_y[i]);
    if (out.edgeflow.valid[i] && (!out.have_lk || out.lk.valid[i]) && out.edgeflow_filtered.valid[i] &&
        (!out.have_lk || out.lk_filtered.valid[i]) && (!out.have_paper || out.paper.valid[i]) &&
        out.t_s[i] >= out.scored_from_s) {
      out.common[i] = 1;
      ++out.common_frames;
    }
  }
  if (out.common_frames == 0) {
    const auto truth = std::count(out.gt_valid.begin(), out.gt_valid.end(), 1);
    throw std::runtime_error(dir + ": no frame could be scored: of " + std::to_string(n) + " frames " +
                             std::to_string(truth) + " have OptiTrack truth, " + std::to_string(out.edgeflow.frames_valid) +
                             " a valid EdgeFlow velocity" +
                             (out.have_lk ? ", " + std::to_string(out.lk.frames_valid) + " a valid LK velocity" : std::string()) +
                             ", " + std::to_string(out.edgeflow_filtered.frames_valid) + " a published filtered estimate" +
                             ", and none has all of them");
  }
  for (MethodResult* m : {&out.edgeflow, &out.edgeflow_filtered, &out.lk, &out.lk_filtered, &out.paper}) {
    if (((m == &out.lk || m == &out.lk_filtered) && !out.have_lk) || (m == &out.paper && !out.have_paper)) continue;
    std::vector<double> ex, ey, gx, gy;
    collect(out, *m, ex, ey, gx, gy);
    m->metrics = metrics_on(ex, ey, gx, gy);
  }
  return out;
}

std::array<double, 2> truth_mean_square(const TakeResult& take) {
  std::vector<double> ex, ey, gx, gy;
  collect(take, take.edgeflow, ex, ey, gx, gy);
  std::array<double, 2> out{NAN, NAN};
  if (gx.empty()) return out;
  double sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < gx.size(); ++i) {
    sx += gx[i] * gx[i];
    sy += gy[i] * gy[i];
  }
  out = {sx / static_cast<double>(gx.size()), sy / static_cast<double>(gy.size())};
  return out;
}

AxisMetrics pooled_metrics(const std::vector<TakeResult>& takes, bool lk) {
  return pooled_metrics(takes, lk ? &TakeResult::lk : &TakeResult::edgeflow);
}

AxisMetrics pooled_metrics(const std::vector<TakeResult>& takes, MethodResult TakeResult::*method) {
  std::vector<double> ex, ey, gx, gy;
  for (const TakeResult& t : takes) collect(t, t.*method, ex, ey, gx, gy);
  return metrics_on(ex, ey, gx, gy);
}

}  // namespace edgeflight::offline
