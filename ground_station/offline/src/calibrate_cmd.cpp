// `efctl calibrate stereo DIR --known-height H|optitrack -o board.yaml [--first-s S]`: the board
// calibration file (edgeflow/board_file.hpp) measured on one take.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/edgeflow/board_file.hpp"
#include "edgeflight/offline/axis_fit.hpp"
#include "edgeflight/offline/cli_util.hpp"
#include "edgeflight/offline/commands.hpp"
#include "edgeflight/offline/config_file.hpp"
#include "edgeflight/offline/flow_run.hpp"

namespace edgeflight::offline {
namespace {

constexpr const char* kCmd = "calibrate stereo";
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct CalibrateArgs {
  std::string dir;
  std::string reference;  // --known-height: metres or "optitrack"
  std::string out;
  std::optional<double> first_s;
  std::string config;
  std::string name = "stereoboard";
  std::string side_by_side = "auto";
};

std::string utc_date() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[16];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d", &tm);
  return buf;
}

std::string take_name(const std::string& dir) {
  const std::filesystem::path p = std::filesystem::path(dir).lexically_normal();
  return p.filename().empty() ? p.parent_path().filename().string() : p.filename().string();
}

// EdgeFlow's image-axis velocity per frame (both axes valid), the MethodResult the axis fit takes.
MethodResult edgeflow_velocities(const std::vector<FlowRow>& rows) {
  MethodResult m;
  m.name = "EdgeFlow";
  m.vx.assign(rows.size(), 0.0);
  m.vy.assign(rows.size(), 0.0);
  m.valid.assign(rows.size(), 0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].vx_valid || !rows[i].vy_valid) continue;
    m.vx[i] = rows[i].vx_m_s;
    m.vy[i] = rows[i].vy_m_s;
    m.valid[i] = 1;
  }
  return m;
}

// The mapping on the frames in the window: truth = mean OptiTrack velocity over each processed
// frame's interval (as efctl eval scores), heading from the yaw at its middle.
edgeflow::BoardMapping fit_mapping(const dataset::Sequence& seq, const dataset::OptiTrackTrack& track,
                                   const edgeflow::Config& config, const std::vector<std::uint8_t>& in_window) {
  FlowRunOptions fo;
  fo.config = config;
  FlowRunStats st;
  const std::vector<FlowRow> rows = run_flow(seq, fo, st);
  const std::size_t n = rows.size();
  std::vector<double> vX(n, 0.0), vZ(n, 0.0), yaw(n, 0.0);
  std::vector<std::uint8_t> truth(n, 0);
  long prev = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (!rows[i].processed) continue;
    if (prev >= 0 && in_window[i]) {
      const double t0 = rows[static_cast<std::size_t>(prev)].t_s, t1 = rows[i].t_s;
      IntervalTruth g;
      if (interval_truth(track, t0, t1, g)) {
        vX[i] = g.vX;
        vZ[i] = g.vZ;
        yaw[i] = g.yaw_rad;
        truth[i] = 1;
      }
    }
    prev = static_cast<long>(i);
  }
  const MethodResult ef = edgeflow_velocities(rows);
  const TakeAxisFit fit = fit_take_axes({&ef}, truth, vX, vZ, yaw);
  edgeflow::BoardMapping m;
  m.frames = fit.mapping.samples;
  if (m.frames == 0) return m;
  m.angle_deg = fit.mapping.angle_rad * kRadToDeg;
  m.reflected = fit.mapping.reflected;
  m.yaw_sign = fit.yaw_sign;
  m.residual_m_s = fit.mapping.residual_rms;
  return m;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

void run_calibrate(const CalibrateArgs& a) {
  dataset::SequenceOptions so;
  if (a.side_by_side != "auto") so.side_by_side = parse_side_by_side(kCmd, a.side_by_side);
  dataset::Sequence seq;
  std::string err;
  if (!dataset::open_sequence(a.dir, so, seq, err)) fail(kCmd, err);
  if (!seq.stereo()) fail(kCmd, a.dir + ": not a stereo sequence (a stereo-board take, or --side-by-side for a generic folder)");
  if (a.first_s && !(*a.first_s > 0.0 && std::isfinite(*a.first_s))) fail(kCmd, "--first-s must be a positive number of seconds");

  edgeflow::Config config;
  try {
    if (!a.config.empty()) apply_config_file(a.config, config);
    int w = 0, h = 0;
    if (!sequence_image_size(seq, w, h, err)) fail(kCmd, err);
    fit_config_to_size(config, w, h);
    config.validate();
  } catch (const CLI::Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(kCmd, e.what());
  }

  // Frames inside the part of the take the calibration may use.
  const std::size_t n = seq.frames.size();
  std::vector<std::uint8_t> in_window(n, 0);
  double t_first = NAN;
  for (const dataset::FrameEntry& f : seq.frames) {
    if (std::isfinite(f.stamp_s)) {
      t_first = f.stamp_s;
      break;
    }
  }
  int window_frames = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = seq.frames[i].stamp_s;
    in_window[i] = std::isfinite(t) && (!a.first_s || t - t_first <= *a.first_s);
    window_frames += in_window[i];
  }
  if (window_frames == 0) fail(kCmd, a.dir + ": no frame within the first " + fmt("%g", a.first_s.value_or(0.0)) + " s");

  const bool optitrack = a.reference == "optitrack";
  std::vector<double> heights(n, NAN);
  dataset::OptiTrackTrack track;
  if (optitrack) {
    if (seq.optitrack_path.empty()) fail(kCmd, "--known-height optitrack: no position.dat in " + seq.dir);
    if (!dataset::read_optitrack(seq.optitrack_path, {}, track, err)) fail(kCmd, err);
    for (std::size_t i = 0; i < n; ++i) {
      dataset::Vec3d p;
      if (in_window[i] && track.position_at(seq.frames[i].stamp_s, p)) heights[i] = p.y;
    }
  } else {
    double h = 0.0;
    std::istringstream ss(a.reference);
    if (!(ss >> h) || !ss.eof() || !(h > 0.0) || !std::isfinite(h)) {
      fail(kCmd, "--known-height '" + a.reference + "' is neither a positive height [m] nor 'optitrack'");
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (in_window[i]) heights[i] = h;
    }
  }
  const CalibrationResult cal = optitrack ? calibrate_from_heights(seq, config, heights)
                                          : calibrate_from_heights(seq, config, heights, 0.0, INFINITY);
  if (!cal.valid) {
    fail(kCmd, a.dir + ": disparity-offset calibration failed (no frame with a valid stereo match" +
                   std::string(optitrack ? " and an OptiTrack height in [0.3, 5] m" : "") + " in the part used)");
  }
  config.disparity_offset_px = cal.offset_px;

  edgeflow::BoardInfo board;
  board.name = a.name;
  board.source = take_name(a.dir) + " (" + (optitrack ? std::string("optitrack") : "known height " + a.reference + " m") +
                 ", " + (a.first_s ? "first " + fmt("%g", *a.first_s) + " s" : std::string("whole take")) + ")";
  board.date = utc_date();
  board.frames = cal.used;
  board.disparity_offset_spread_px = cal.mad_px;
  if (optitrack) {
    try {
      board.mapping = fit_mapping(seq, track, config, in_window);
    } catch (const std::exception& e) {
      fail(kCmd, e.what());
    }
  }

  const std::string text = "# Board calibration written by efctl calibrate stereo; use it with --board FILE\n"
                           "# (efctl flow / eval, edgeflow_service).\n" +
                           edgeflow::board_file_yaml(board, config);
  {
    std::ofstream f(a.out);
    if (!f) fail(kCmd, a.out + ": cannot open for writing");
    f << text;
    if (!f) fail(kCmd, a.out + ": write failed");
  }
  std::ostringstream s;
  s << a.out << ": board '" << board.name << "' from " << board.source << ": disparity offset "
    << fmt("%.3f", cal.offset_px) << " px (MAD " << fmt("%.3f", cal.mad_px) << " px, " << cal.used << " frames)";
  if (board.mapping.frames > 0) {
    s << "; image-axis mapping " << (board.mapping.reflected ? "reflection" : "rotation") << " "
      << fmt("%.1f", board.mapping.angle_deg) << " deg, yaw sign " << board.mapping.yaw_sign << ", residual "
      << fmt("%.3f", board.mapping.residual_m_s) << " m/s (" << board.mapping.frames << " frames)";
  } else if (optitrack) {
    s << "; image-axis mapping not measured (no frame with both a valid velocity and OptiTrack truth)";
  }
  std::cout << s.str() << '\n';
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cal = app.add_subcommand("calibrate", "Measure a sensor's calibration on a recorded take");
  cal->require_subcommand(1);
  CLI::App* sub = cal->add_subcommand(
      "stereo", "Stereo board: disparity offset (and, with OptiTrack, the image-axis mapping) into a board file");
  sub->add_option("dir", args->dir, "Take folder (stereo-board layout, or a side-by-side generic folder)")->required();
  sub->add_option("--known-height", args->reference,
                  "Height reference: H = the board's known height [m] over the frames used, or 'optitrack' "
                  "(position.dat)")
      ->required();
  sub->add_option("-o,--output", args->out, "Board file to write (YAML)")->required();
  sub->add_option("--first-s", args->first_s, "Use only the frames within the first S seconds of the take");
  sub->add_option("--config", args->config, "YAML file with EdgeFlow Config keys (the disparity search range)");
  sub->add_option("--name", args->name, "Board name recorded in the file (default stereoboard)");
  sub->add_option("--side-by-side", args->side_by_side,
                  "Generic folder images hold two cameras: left-left (left camera = left half) | left-right");
  sub->callback([args] { run_calibrate(*args); });
}

}  // namespace edgeflight::offline
