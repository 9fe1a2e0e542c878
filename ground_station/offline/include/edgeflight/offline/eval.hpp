#pragma once
// `efctl eval`: the paper's off-line comparison (Fig. 5) of EdgeFlow and a Lucas-Kanade baseline
// against OptiTrack, per take and pooled. See README.md ("Evaluation") for every choice below.
//
// Per take (a stereo-board folder with position.dat):
//  1. OptiTrack cleaned (dataset/optitrack.hpp: no-tracking rows, repeated poses/stamps dropped,
//     split into valid stretches at gaps > 0.25 s).
//  2. EdgeFlow disparity offset calibrated from OptiTrack height on this take (median of
//     raw disparity - B f / h over frames with 0.3 m <= h <= 5 m), then EdgeFlow run over the
//     frames (repeated images / bad stamps skipped) with its own stereo height.
//  3. Lucas-Kanade (when built with the OpenCV baselines, ef_baselines): Shi-Tomasi corners in the previous frame, single-level
//     pyramidal LK into the current one, mean displacement of the tracked corners, scaled with the
//     OptiTrack height at the frame, over the same consecutive frame pairs EdgeFlow sees.
//  4. Ground truth at frame k: the mean OptiTrack velocity over the frame interval
//     [t_{k-1}, t_k] (positions interpolated to the two image stamps inside one valid stretch,
//     differenced): exactly the motion the per-frame measurement of frame k observes. The
//     horizontal world velocity (X, Z) is turned by the OptiTrack yaw into the heading frame and
//     mapped to image axes by a 2x2 orthogonal matrix fitted per take (see fit below).
//  5. The product's filtered velocity of each method (filtered.hpp): the controller core run over
//     EdgeFlow's results, and over LK's mean flows with the OptiTrack height, with the dataset's
//     derived gyro for de-rotation, as controller_service would on a replay of the take.
//     A filtered row scores the estimate the controller published after each frame, valid or not
//     (the controller's own flag is kept in ef_filter_run / lk_filter_run and counted in the output).
//  6. Metrics on the scored frames where truth and every raw method (EdgeFlow, LK, the paper's)
//     are valid and both filtered rows published an estimate (the same frames for all rows).
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/dataset/stereoboard.hpp"
#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/offline/filtered.hpp"
#include "edgeflight/offline/latency_fit.hpp"

namespace edgeflight::offline {

struct AxisMetrics {
  double mse_x = 0.0, mse_y = 0.0;
  double nmxm_x = 0.0, nmxm_y = 0.0;
};

struct MethodResult {
  std::string name;
  std::vector<double> vx, vy;       // per frame of the take, image axes [m/s]
  std::vector<std::uint8_t> valid;  // per frame
  AxisMetrics metrics;              // over the take's common frames
  double mean_compute_us = 0.0;     // per processed frame
  int frames_valid = 0;
};

struct TakeResult {
  std::string dir;
  std::string name;  // folder name
  std::vector<double> t_s;
  std::vector<double> gt_x, gt_y;     // image axes [m/s]
  std::vector<std::uint8_t> gt_valid;
  std::vector<double> gt_height_m;    // NaN where invalid
  std::vector<double> ef_height_m;    // NaN where invalid
  std::vector<std::uint8_t> common;   // frames used for the metrics
  int common_frames = 0;
  double disparity_offset_px = 0.0;
  int calibration_frames = 0;
  dataset::AxisMapping mapping;
  int yaw_sign = 0;                   // heading frame used: world turned by yaw_sign * yaw
  double ef_mapping_angle_deg = 0.0;  // angle each method alone would have given (transparency)
  double lk_mapping_angle_deg = 0.0;
  MethodResult edgeflow;
  MethodResult lk;
  bool have_lk = false;
  MethodResult edgeflow_filtered;  // the controller's estimate from EdgeFlow's results
  MethodResult lk_filtered;        // ... from LK's flows (only with have_lk)
  FilteredSeries ef_filter_run, lk_filter_run;  // counters of those runs
  LatencyFit latency;              // the frame stamps' delay (only with EvalOptions::fit_latency)
  MethodResult paper;  // the paper's plain method (paper_method.hpp), when EvalOptions::paper_config
  bool have_paper = false;
  // Frames before this stamp calibrated the take and are not scored (EvalOptions::calibration_window_s).
  double scored_from_s = -INFINITY;
  std::string calibration;  // how offset and mapping were obtained (protocol.hpp), for the output
};

// The image-axis mapping of a take (heading convention and 2x2 orthogonal matrix), as fitted.
struct ImageAxisCalibration {
  dataset::AxisMapping mapping;
  int yaw_sign = 1;
};

struct EvalOptions {
  edgeflow::Config config;
  bool run_lk = true;           // ignored without ef_baselines (lk_available())
  // The board's disparity offset, calibrated elsewhere (another take of the session); unset: each
  // take is calibrated on its own OptiTrack heights (optimistic: the truth scores itself).
  std::optional<double> disparity_offset_px;
  // Mapping calibrated elsewhere (another take of the session); unset: fitted on this take.
  std::optional<ImageAxisCalibration> mapping;
  // > 0: the offset (unless given) and the mapping (unless given) are calibrated on the frames of
  // the take's first calibration_window_s seconds only, and only the frames after them are scored.
  double calibration_window_s = 0.0;
  // Also score the paper's plain method on the same frames (same offset and mapping).
  std::optional<edgeflow::Config> paper_config;
  dataset::OptiTrackConfig optitrack;
  dataset::SequenceOptions sequence;  // how the folder is opened (a simulated take: simulate.hpp)
  FilteredOptions filtered;           // the controller configuration and derived gyro of the filtered rows
  bool fit_latency = false;           // also measure the stamps' delay (latency_fit.hpp); scoring is unchanged
};

// Throws std::runtime_error with a one-line message (missing folder / position.dat, no images).
TakeResult evaluate_take(const std::string& dir, const EvalOptions& options);

// Pooled metrics over the common frames of several takes (vectors concatenated in take order).
AxisMetrics pooled_metrics(const std::vector<TakeResult>& takes, bool lk);
AxisMetrics pooled_metrics(const std::vector<TakeResult>& takes, MethodResult TakeResult::*method);

// Mean of truth^2 per image axis over the take's common frames (the scale of normalised MSE).
std::array<double, 2> truth_mean_square(const TakeResult& take);

// Heading-frame horizontal velocity (a, b) = R(sign * yaw) * (vX, vZ).
std::array<double, 2> heading_frame(double vX, double vZ, double yaw_rad, int sign);

// The take folder's name (trailing separators ignored).
std::string take_name(const std::string& dir);

bool lk_available();  // built with ef_baselines (OpenCV)

}  // namespace edgeflight::offline
