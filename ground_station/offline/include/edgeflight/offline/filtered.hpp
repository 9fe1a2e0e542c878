#pragma once
// The product's filtered velocity offline: the controller core (controller::Controller, the class
// controller_service wraps) run over a take's per-frame flow measurements and the dataset's derived
// gyro, fed as the live stack `hw_bridge dataset` -> `edgeflow_service` -> `controller_service`
// feeds it (README "Filtered velocity" lists every step), without DDS.
//
//  - Gyro: the body rates of the OptiTrack attitude (OptiTrackTrack::body_rates_at over
//    +-half_window_s) every 1 / rate_hz s from the first to the last cleaned sample, where valid:
//    the ImuSample stream `hw_bridge dataset` publishes (defaults = its --imu-rate and
//    --derivative-window), stamped on the take's clock, used as w_B as it is.
//  - Per frame, in order: the samples up to the first one at or after the frame's stamp are in the
//    gyro ring (what edgeflow_service waits for before it handles a frame); the frame's stamp joins
//    the flow core's frame history (cleared when the core starts again); a frame with a result gets
//    the rotation over each axis's horizon (geometry::rotation_over_horizons on that history) and
//    goes to Controller::on_flow as the EdgeFlowResult -> FlowInput conversion gives it.
//  - The controller is never armed (nobody commands it): the estimator's model acceleration is 0
//    and its fallback height the hover height, as in controller_service on a replay.
// Output per frame with a result: the estimate controller_service publishes after it, in the
// camera's image axes (R_BC^T v_B: along +x_C, +y_C, the convention of the raw rows), and the
// estimate's own validity flag (false while an axis has no recent measurement: low quality,
// no rotation, ...; its value is then the prediction, 0 for an axis never measured).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "edgeflight/controller/config.hpp"
#include "edgeflight/controller/types.hpp"
#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/geometry/gyro_integrator.hpp"

namespace edgeflight::offline {

struct GyroSample {
  double t_s = 0.0;  // take clock
  Eigen::Vector3d w_B_rad_s = Eigen::Vector3d::Zero();
};

// hw_bridge dataset's --imu-rate / --derivative-window defaults are these (one place: ef_dataset).
using DerivedGyroOptions = dataset::DerivedRatesConfig;

// The derived gyro as `hw_bridge dataset` publishes it (dataset::derived_body_rates).
std::vector<GyroSample> derived_gyro(const dataset::OptiTrackTrack& track, const DerivedGyroOptions& options);

// What one frame gives the controller path.
struct FrameMeasurement {
  enum class Kind : std::uint8_t {
    kNone,     // the flow core never saw the frame (skipped): no stamp, no result
    kRestart,  // the core (re)started on it: the frame history begins here, no result
    kResult,   // a result: its stamp joins the history and `flow` goes to the controller
  };
  Kind kind = Kind::kNone;
  controller::FlowInput flow;  // stamp and rotation are filled in by run_filtered
};

// EdgeFlow's result as edgeflow_service publishes it (invalid axes as 0 with quality 0, height
// only when valid, dt_s as its float field) and as the controller node reads it back.
FrameMeasurement edgeflow_measurement(const edgeflow::FlowResult& r, bool processed);
// A mean flow over one frame pair (horizon 1) with a known height: the Lucas-Kanade baseline
// through the same path. Quality 1 where the tracker gave a flow, else 0 (not measured).
FrameMeasurement mean_flow_measurement(bool valid, double flow_x_px, double flow_y_px, double height_m, double dt_s);

struct FilteredOptions {
  // controller_service's configuration: its defaults (deploy/stacks start it without --config).
  controller::ControllerConfig controller;
  // edgeflow_service's node.gyro (only max_gap_s and max_extrapolation_s matter offline).
  geometry::GyroConfig gyro = [] {
    geometry::GyroConfig g;
    g.max_wait_s = 0.2;
    return g;
  }();
  DerivedGyroOptions derived;
};

struct FilteredSeries {
  std::vector<double> vx, vy;           // image axes [m/s], per frame
  std::vector<std::uint8_t> published;  // the controller took this frame's result and published an estimate
  std::vector<std::uint8_t> valid;      // ... flagged valid
  controller::Counters counters;
  int results = 0;                      // flow results the controller took
  int rotation_valid = 0;               // of them, with a valid rotation
  int estimates_valid = 0;              // of them, with a valid estimate
};

// `t_s` and `frames` have one entry per frame of the take. Throws std::invalid_argument for an
// invalid controller configuration (once, before the first frame).
FilteredSeries run_filtered(const std::vector<double>& t_s, const std::vector<FrameMeasurement>& frames,
                            const std::vector<GyroSample>& gyro, const FilteredOptions& options);

// controller_service's --config file (keys controller.camera.*, .estimator.*, .guidance.*,
// .modes.*; controller.node.* are the DDS node's and are ignored). Throws config::ConfigError.
void apply_controller_config_file(const std::string& path, controller::ControllerConfig& config);
void apply_controller_config_text(const std::string& yaml_text, const std::string& origin,
                                  controller::ControllerConfig& config);

}  // namespace edgeflight::offline
