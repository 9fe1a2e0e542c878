// A stereo board's calibration as a file (`efctl calibrate stereo TAKE ... -o board.yaml`), read
// by `efctl flow/eval --board FILE` and `edgeflow_service --board FILE` as a configuration layer
// over the defaults and --config:
//
//   board:                                  # what was measured, where and how (metadata)
//     name: stereoboard
//     source: take3 (optitrack, whole take)
//     date: 2026-12-18
//     frames: 310
//     disparity_offset_spread_px: 0.21
//     mapping: {frames: 300, angle_deg: -92.1, reflected: false, yaw_sign: 1, residual_m_s: 0.04}
//   edgeflow:
//     disparity_offset_px: 1.12             # the Config key the calibration sets (its one place)
//
// `edgeflow:` takes any key of edgeflow::Config (config.hpp); every other key is an error naming
// it. The structs below are plain (no YAML, the core can hold them); reading and writing the file
// is ef_edgeflow_board (board_file.cpp, yaml-cpp), shared by the service and the ground tools.
#pragma once

#include <string>

#include "edgeflight/config/param.hpp"
#include "edgeflight/edgeflow/config.hpp"

namespace edgeflight::edgeflow {

// Image-axis mapping of the board on the motion-capture body: image velocity = M * R(yaw_sign *
// yaw) * (vX, vZ) (the fit of `efctl eval`, dataset::fit_axis_mapping). frames = 0: not measured
// (a --known-height calibration has no truth velocity).
struct BoardMapping {
  int frames = 0;
  double angle_deg = 0.0;
  bool reflected = false;
  int yaw_sign = 1;
  double residual_m_s = 0.0;

  template <class V>
  void visit(V& v) {
    v("frames", frames, {.unit = "frames", .min = 0, .doc = "frames the fit used; 0: not measured"});
    v("angle_deg", angle_deg, {.unit = "deg", .min = -180, .max = 180, .doc = "rotation angle of M (reflected: M = R(angle) diag(1, -1))"});
    v("reflected", reflected, {.doc = "M includes a reflection"});
    v("yaw_sign", yaw_sign, {.min = -1, .max = 1, .doc = "heading frame: the world turned by yaw_sign * OptiTrack yaw (0: not turned)"});
    v("residual_m_s", residual_m_s, {.unit = "m/s", .min = 0, .doc = "RMS of |image velocity - M heading velocity| over the fit"});
  }
  bool operator==(const BoardMapping&) const = default;
};

struct BoardInfo {
  std::string name;
  std::string source;
  std::string date;
  int frames = 0;
  double disparity_offset_spread_px = 0.0;
  BoardMapping mapping;

  template <class V>
  void visit(V& v) {
    v("name", name, {.doc = "the board"});
    v("source", source, {.doc = "the take calibrated on, the reference (optitrack | known height) and the part used"});
    v("date", date, {.doc = "day of the calibration (UTC, YYYY-MM-DD)"});
    v("frames", frames, {.unit = "frames", .min = 0, .doc = "frames the disparity offset's median used"});
    v("disparity_offset_spread_px", disparity_offset_spread_px,
      {.unit = "px", .min = 0, .doc = "median absolute deviation of the per-frame offsets"});
    v.section("mapping", mapping);
  }
  bool operator==(const BoardInfo&) const = default;
};

// Applies the board file at `path` over `config` and returns its metadata. Throws
// config::ConfigError with one line naming the file and the key; `config` is untouched then.
BoardInfo apply_board_file(const std::string& path, Config& config);
BoardInfo apply_board_text(const std::string& yaml_text, const std::string& origin, Config& config);

// The file: `board:` with every key's doc, `edgeflow:` with the keys a calibration sets
// (disparity_offset_px). apply_board_text() reads it back.
std::string board_file_yaml(const BoardInfo& board, const Config& config);

}  // namespace edgeflight::edgeflow
