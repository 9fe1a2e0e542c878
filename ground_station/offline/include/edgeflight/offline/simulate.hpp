#pragma once
// `efctl eval --simulate`: a take's trajectory rendered by the simulator (sim::TrajectorySimulator:
// the take's OptiTrack poses, at its own frame stamps, over the simulator's scene) and written
// as a take folder, so that EdgeFlow and the scoring run on it through evaluate_take exactly as
// on the recorded one.
//
// The folder holds one side-by-side PGM per frame of the take (N.pgm, 2w x h, the LEFT camera in
// the RIGHT half as on the stereo board), stamps.txt (`NAME STAMP`, the take's stamps in file
// order, flagged ones included, so the same frames are flagged and skipped), and a copy of the
// take's position.dat (the same truth). Open it with simulated_sequence_options().
#include <string>

#include "edgeflight/dataset/stereoboard.hpp"
#include "edgeflight/sim/config.hpp"
#include "edgeflight/sim/trajectory.hpp"

namespace edgeflight::offline {

struct SimulatedTake {
  std::string dir;
  int frames = 0;
  int frames_held = 0;  // stamps without a tracked pose (rendered from the nearest one)
  int frames_repeated = 0;  // the previous frame again (the camera's repeat rate)
};

// Throws std::runtime_error with a one-line message (bad take folder, no OptiTrack, IO failure);
// `out_dir` is created (it must not exist yet, or be empty).
SimulatedTake render_take(const std::string& take_dir, const sim::SimConfig& config, const sim::TrajectoryOptions& options,
                          const std::string& out_dir);

// How the rendered folder is opened (the stereo board's side-by-side arrangement).
dataset::SequenceOptions simulated_sequence_options();

// SimConfig keys from a YAML file in the layout of `hw_bridge sim --config` (its bridge.* and
// preview.* sections belong to the node and are ignored). Throws config::ConfigError.
void apply_sim_config_file(const std::string& path, sim::SimConfig& config);

}  // namespace edgeflight::offline
