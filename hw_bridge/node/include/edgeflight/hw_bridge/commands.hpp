#pragma once
// The three sources of the `hw_bridge` executable as CLI11 subcommands:
//   hw_bridge sim     [--config FILE] [--seed N]
//   hw_bridge dataset DIR [--rate R] [--loop] [--keep-flagged] [--wait-subscribers N]
//   hw_bridge v4l2    --device /dev/videoN [--width W --height H --stereo --left-is-right-half --rate HZ]
// each with the common options (--domain, --vehicle, --profile, --participant-profile,
// --log-level; --config for sim). main() only builds the app and calls run() inside runtime::run_main.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "edgeflight/runtime/app.hpp"

namespace edgeflight::hw_bridge {

struct SimArgs {
  std::optional<std::uint64_t> seed;  // overrides sim.seed from the config file
};

struct DatasetArgs {
  std::string dir;
  double rate = 1.0;            // replay speed factor (publish times scaled by 1/rate; stamps are not)
  bool loop = false;
  bool keep_flagged = false;    // also publish repeated images / burst frames / non-increasing stamps
  int wait_subscribers = 0;     // wait for this many frame readers before starting (0 = start at once)
  double wait_timeout_s = 30.0;
  double imu_rate_hz = 100.0;   // rate of the derived body-rate samples
  double derivative_half_window_s = 0.1;  // central-difference half window for velocity and body rates
};

struct V4l2Args {
  std::string device;
  int width = 128;              // output size per camera
  int height = 96;
  int capture_width = 640;      // requested from the driver (it may grant another size)
  int capture_height = 480;
  bool stereo = false;          // side-by-side stereo frame
  bool left_is_right_half = false;
  double rate = 0.0;            // requested frame rate, 0 = the driver's
};

class Commands {
 public:
  // Registers the subcommands (and requires exactly one).
  void add_to(CLI::App& app);
  const runtime::CommonOptions& common() const { return common_; }
  // Runs the chosen source until SIGINT/SIGTERM (or, for a dataset without --loop, the end).
  int run();

 private:
  runtime::CommonOptions common_;
  SimArgs sim_;
  DatasetArgs dataset_;
  V4l2Args v4l2_;
  CLI::App* sim_cmd_ = nullptr;
  CLI::App* dataset_cmd_ = nullptr;
  CLI::App* v4l2_cmd_ = nullptr;
};

int run_sim(const runtime::CommonOptions& common, const SimArgs& args);
int run_dataset(const runtime::CommonOptions& common, const DatasetArgs& args);
int run_v4l2(const runtime::CommonOptions& common, const V4l2Args& args);

}  // namespace edgeflight::hw_bridge
