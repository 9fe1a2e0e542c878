#pragma once
// How long after its exposure a take's frame is stamped (the recording chain's delay: the board
// sends each image to the logging computer before the logger stamps it), measured on the take.
//
// EdgeFlow run with the previous frame only (adaptive_horizon off) measures the image motion
// between the exposures of frames k-1 and k, so no estimator lag enters. Its correlation with
// the OptiTrack mean velocity over [t_{k-1} - L, t_k - L] (mapped to image axes with the take's
// fitted mapping; uncentred, both axes pooled) peaks where L is the stamps' delay. L is scanned
// over [min_s, max_s] in step_s on the frames whose truth exists at every L.
#include <vector>

#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/dataset/stereoboard.hpp"
#include "edgeflight/offline/flow_run.hpp"

namespace edgeflight::offline {

struct LatencyFitOptions {
  double min_s = -0.1;
  double max_s = 0.5;
  double step_s = 0.01;
};

struct LatencyFit {
  bool valid = false;          // at least 20 frames with truth at every lag
  double latency_s = 0.0;      // stamp - exposure at the correlation's peak
  double correlation = 0.0;    // at the peak
  double correlation_at_zero = 0.0;
  int frames = 0;
};

// `flow` carries the EdgeFlow configuration (its disparity offset included); its
// adaptive_horizon is switched off here. `mapping` / `yaw_sign`: the take's fitted image-axis map.
LatencyFit fit_frame_latency(const dataset::Sequence& seq, const dataset::OptiTrackTrack& track, FlowRunOptions flow,
                             const dataset::AxisMapping& mapping, int yaw_sign, const LatencyFitOptions& options = {});

}  // namespace edgeflight::offline
