#pragma once
// The image-axis mapping of a take (what `efctl eval` scores with and `efctl calibrate stereo`
// writes into the board file): which heading convention and which 2x2 orthogonal map take the
// OptiTrack horizontal velocity to the methods' image-axis velocities.
#include <cstdint>
#include <vector>

#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/offline/eval.hpp"

namespace edgeflight::offline {

struct TakeAxisFit {
  dataset::AxisMapping mapping;
  int yaw_sign = 0;                     // heading frame: world turned by yaw_sign * yaw
  std::vector<double> method_angle_rad;  // the angle each method alone would have given
};

// The truth one frame pair measures (eval.hpp, rule 4): OptiTrack's mean horizontal velocity
// (world X, Z) over [t0_s, t1_s] and its yaw at the middle; false outside one valid stretch.
struct IntervalTruth {
  double vX = 0.0, vZ = 0.0, yaw_rad = 0.0;
};
bool interval_truth(const dataset::OptiTrackTrack& track, double t0_s, double t1_s, IntervalTruth& out);

// For each heading convention (yaw sign +1, 0, -1) the map is fitted on all `methods`' valid
// frames together (no method gets a mapping tuned to itself alone) against the truth
// (world vX, vZ and yaw per frame, where truth_valid); the convention with the smallest residual
// wins. Without any usable frame: identity, yaw sign 0, angles 0.
TakeAxisFit fit_take_axes(const std::vector<const MethodResult*>& methods, const std::vector<std::uint8_t>& truth_valid,
                          const std::vector<double>& vX, const std::vector<double>& vZ, const std::vector<double>& yaw);

}  // namespace edgeflight::offline
