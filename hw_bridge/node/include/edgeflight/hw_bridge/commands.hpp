#pragma once
// The three sources of the `hw_bridge` executable as CLI11 subcommands:
//   hw_bridge sim     [--seed N]
//   hw_bridge dataset DIR [--rate R] [--loop] [--keep-flagged] [--wait-subscribers N]
//   hw_bridge v4l2    --device /dev/videoN [--width W --height H --stereo --left-is-right-half --rate HZ]
// each with the common options (--domain, --vehicle, --profile, --participant-profile,
// --log-level, --config FILE, --print-config). The options of dataset and v4l2 override the keys
// of the same name under `dataset:` / `v4l2:` in the --config file; every source also reads
// `preview:` (the camera preview, preview/preview.hpp). main() only builds the app
// and calls run() inside runtime::run_main.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "edgeflight/config/param.hpp"
#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/preview/preview.hpp"
#include "edgeflight/runtime/app.hpp"

namespace edgeflight::hw_bridge {

struct SimArgs {
  std::optional<std::uint64_t> seed;  // overrides sim.seed from the config file
  std::string trajectory;             // take folder: fly its OptiTrack poses at its frame stamps
};

struct DatasetArgs {
  std::string dir;              // the take (a command-line argument, not a key)
  double rate = 1.0;            // replay speed factor (publish times scaled by 1/rate; stamps are not)
  bool loop = false;
  bool keep_flagged = false;    // also publish repeated images / burst frames / non-increasing stamps
  int wait_subscribers = 0;     // wait for this many frame readers before starting (0 = start at once)
  double wait_timeout_s = 30.0;
  double imu_rate_hz = dataset::DerivedRatesConfig{}.rate_hz;  // rate of the derived body-rate samples
  // central-difference half window for velocity and body rates
  double derivative_half_window_s = dataset::DerivedRatesConfig{}.half_window_s;
  dataset::OptiTrackConfig optitrack;
  preview::PreviewConfig preview;

  template <class V>
  void visit(V& v) {
    v.group("dataset", [&] {
      v("rate", rate, {.min = 0.01, .max = 100.0, .doc = "replay speed factor (--rate)"});
      v("loop", loop, {.doc = "start again at the end (--loop)"});
      v("keep_flagged", keep_flagged, {.doc = "also publish repeated images, bursts, non-increasing stamps (--keep-flagged)"});
      v("wait_subscribers", wait_subscribers, {.min = 0, .max = 100, .doc = "frame readers to wait for before starting (--wait-subscribers)"});
      v("wait_timeout_s", wait_timeout_s, {.unit = "s", .min = 0.1, .max = 3600.0, .doc = "give up waiting after this (--wait-timeout)"});
      v("imu_rate_hz", imu_rate_hz, {.unit = "Hz", .min = 1.0, .max = 2000.0, .doc = "rate of the derived body-rate samples (--imu-rate)"});
      v("derivative_half_window_s", derivative_half_window_s, {.unit = "s", .min = 0.005, .max = 2.0, .doc = "central-difference half window (--derivative-window)"});
    });
    v.section("optitrack", optitrack);
    v.section("preview", preview);
  }
  bool operator==(const DatasetArgs&) const = default;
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
  preview::PreviewConfig preview;

  template <class V>
  void visit(V& v) {
    v.group("v4l2", [&] {
      v("device", device, {.doc = "V4L2 device, e.g. /dev/video0 (--device)"});
      v.check("device", device, !device.empty(), "a device path such as /dev/video0 (--device)");
      v("width", width, {.unit = "px", .min = 3, .max = 640, .doc = "output width per camera (--width)"});
      v("height", height, {.unit = "px", .min = 3, .max = 480, .doc = "output height per camera (--height)"});
      v("capture_width", capture_width, {.unit = "px", .min = 1, .max = 8192, .doc = "width requested from the driver (--capture-width)"});
      v("capture_height", capture_height, {.unit = "px", .min = 1, .max = 8192, .doc = "height requested from the driver (--capture-height)"});
      v("stereo", stereo, {.doc = "the frame holds two cameras side by side (--stereo)"});
      v("left_is_right_half", left_is_right_half, {.doc = "stereo: the left camera is the right half (--left-is-right-half)"});
      v("rate", rate, {.unit = "Hz", .min = 0.0, .max = 1000.0, .doc = "frame rate requested from the driver, 0 = its default (--rate)"});
    });
    v.section("preview", preview);
  }
  bool operator==(const V4l2Args&) const = default;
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
  DatasetArgs dataset_;  // bound to the command line; only options given override the file
  V4l2Args v4l2_;
  CLI::App* sim_cmd_ = nullptr;
  CLI::App* dataset_cmd_ = nullptr;
  CLI::App* v4l2_cmd_ = nullptr;
};

int run_sim(const runtime::CommonOptions& common, const SimArgs& args);
int run_dataset(const runtime::CommonOptions& common, const DatasetArgs& args);
int run_v4l2(const runtime::CommonOptions& common, const V4l2Args& args);

}  // namespace edgeflight::hw_bridge
