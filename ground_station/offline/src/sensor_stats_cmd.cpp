// `efctl sensor-stats DIR... [--json] [--static-speed M_S] [--static-rate RAD_S] [--static-frames N]`:
// the camera figures of recorded takes that the simulator's sensor model takes its defaults from.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/dataset/stereoboard.hpp"
#include "edgeflight/offline/cli_util.hpp"
#include "edgeflight/offline/commands.hpp"
#include "edgeflight/offline/flow_run.hpp"
#include "edgeflight/offline/sensor_stats.hpp"

namespace edgeflight::offline {
namespace {

struct SensorStatsArgs {
  std::vector<std::string> dirs;
  bool json = false;
  SensorStatsOptions options;
};

struct TakeStats {
  std::string name;
  SensorStats s;
  bool have_offset = false;
  CalibrationResult offset;
  int unreadable_frames = 0;   // listed but not loadable: left out of every figure
  std::string truth_error;     // position.dat present but not readable: no rest, no offset
};

std::string take_name(const std::string& dir) {
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  const auto slash = d.find_last_of('/');
  return slash == std::string::npos ? d : d.substr(slash + 1);
}

TakeStats measure(const std::string& dir, const SensorStatsOptions& options) {
  TakeStats out;
  out.name = take_name(dir);
  dataset::Sequence seq;
  std::string err;
  if (!dataset::open_sequence(dir, {}, seq, err)) fail("sensor-stats", err);
  int w = 0, h = 0;
  if (!sequence_image_size(seq, w, h, err)) fail("sensor-stats", err);

  // Rest from the truth: speed and body rate at each frame stamp; no truth = not at rest.
  std::vector<double> speed(seq.frames.size(), NAN), rate(seq.frames.size(), NAN);
  dataset::OptiTrackTrack track;
  const bool have_track = !seq.optitrack_path.empty() && dataset::read_optitrack(seq.optitrack_path, {}, track, err);
  if (!seq.optitrack_path.empty() && !have_track) {
    out.truth_error = err;
    std::cerr << "sensor-stats: " << out.name << ": " << err << " (no rest detection, no disparity offset)\n";
  }
  if (have_track) {
    for (std::size_t i = 0; i < seq.frames.size(); ++i) {
      dataset::Vec3d v, wb;
      if (track.velocity_at(seq.frames[i].stamp_s, options.truth_half_window_s, v) &&
          track.body_rates_at(seq.frames[i].stamp_s, options.truth_half_window_s, wb)) {
        speed[i] = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
        rate[i] = std::sqrt(wb.x * wb.x + wb.y * wb.y + wb.z * wb.z);
      }
    }
  }
  const std::vector<std::uint8_t> at_rest = static_frames(speed, rate, options);

  SensorStatsAccumulator acc(w, h, options);
  dataset::StereoFrame frame;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    if (seq.frames[i].unreadable || !dataset::load_frame(seq, i, frame, err, w, h)) {
      ++out.unreadable_frames;
      acc.add_stamp_only(seq.frames[i].stamp_s);
      continue;
    }
    const bool usable = !seq.frames[i].stamp_not_increasing && !seq.frames[i].interval_too_short;
    acc.add(seq.frames[i].stamp_s, frame.left.pixels.data(), frame.right.width > 0 ? frame.right.pixels.data() : nullptr,
            at_rest[i] != 0, usable);
  }
  out.s = acc.finish();
  if (have_track && seq.stereo()) {
    edgeflow::Config config;
    fit_config_to_size(config, w, h);
    out.offset = calibrate_from_optitrack(seq, config, track);
    out.have_offset = out.offset.valid;
  }
  return out;
}

std::string num(double v, const char* f) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

void print_text(const TakeStats& t, const SensorStatsOptions& o) {
  const SensorStats& s = t.s;
  std::cout << t.name << ": " << s.frames << " frames (" << t.unreadable_frames << " unreadable, left out), " << s.static_frames << " at rest (speed < " << o.static_speed_m_s
            << " m/s, rate < " << o.static_rate_rad_s << " rad/s, runs >= " << o.static_min_frames << " frames)\n"
            << "  temporal noise      " << num(s.noise_std_dn, "%.3f") << " DN std (" << s.noise_pairs
            << " pairs at rest), mean level " << num(s.mean_dn, "%.1f") << " DN\n"
            << "  mean change         " << num(s.mean_rel_change_std, "%.4f") << " rel. std all frames, "
            << num(s.static_mean_rel_change_std, "%.4f") << " at rest\n"
            << "  flicker line        " << num(s.flicker_hz, "%.2f") << " Hz, amplitude " << num(s.flicker_amplitude_rel, "%.4f")
            << " (floor " << num(s.flicker_floor_rel, "%.4f") << "): " << (s.flicker_significant ? "significant" : "not above the noise")
            << "\n"
            << "  vignetting          " << num(s.vignetting, "%.3f") << " (fit of 1 - v rho^2), corner/centre "
            << num(s.corner_to_centre, "%.3f") << "\n"
            << "  frame interval      median " << num(s.median_interval_s * 1e3, "%.1f") << " ms, jitter "
            << num(s.jitter_std_s * 1e3, "%.1f") << " ms std\n"
            << "  capture jitter      " << num(s.capture_jitter_std_s * 1e3, "%.1f") << " ms std = "
            << num(s.capture_jitter_period_fraction, "%.3f") << " of the median interval (stamp vs image motion, "
            << s.capture_residuals << " moving textured intervals)\n"
            << "  dropped             " << s.dropped << " (" << num(s.dropped_rate, "%.4f") << " per frame slot), repeated "
            << s.repeated << " (" << num(s.repeated_rate, "%.4f") << "), bursts " << s.bursts << "\n"
            << "  disparity offset    "
            << (t.have_offset ? num(t.offset.offset_px, "%.2f") + " px (MAD " + num(t.offset.mad_px, "%.2f") + " px, " +
                                    std::to_string(t.offset.used) + " frames)"
                              : std::string("- (needs stereo frames and OptiTrack heights)"))
            << "\n"
            << "  partly stale        " << s.partly_stale << " frames (" << num(s.partly_stale_rate, "%.4f")
            << " per interval) with >= " << o.stale_min_rows << " rows equal to the previous frame's, "
            << num(s.stale_rows_mean, "%.1f") << " rows on average\n"
            << "  row-timing split    " << num(s.row_timing_split_std_intervals, "%.3f") << " of the interval (robust std), "
            << num(s.row_timing_split_beyond_fraction, "%.3f") << " of pairs beyond " << o.row_split_beyond_intervals << " (top vs bottom half, " << s.row_timing_pairs
            << " moving textured pairs)\n"
            << "  sharpness change    x " << num(s.sharpness_change_x, "%.3f") << ", y " << num(s.sharpness_change_y, "%.3f")
            << " std of ln(edge energy ratio), consecutive textured frames (" << s.sharpness_pairs << " pairs)\n"
            << "  texture             median " << num(s.median_texture_dn, "%.2f") << " DN/px; below " << o.texture_threshold_dn
            << ": " << num(s.textureless_frame_fraction, "%.3f") << " of frames, " << num(s.textureless_column_fraction, "%.3f")
            << " of columns\n";
}

std::string to_json(const TakeStats& t) {
  const SensorStats& s = t.s;
  std::ostringstream o;
  o << "{\"take\":" << json_string(t.name) << ",\"frames\":" << s.frames << ",\"unreadable_frames\":" << t.unreadable_frames
    << ",\"truth_error\":" << (t.truth_error.empty() ? std::string("null") : json_string(t.truth_error))
    << ",\"static_frames\":" << s.static_frames
    << ",\"noise_pairs\":" << s.noise_pairs << ",\"noise_std_dn\":" << json_number(s.noise_std_dn)
    << ",\"mean_dn\":" << json_number(s.mean_dn) << ",\"mean_rel_change_std\":" << json_number(s.mean_rel_change_std)
    << ",\"static_mean_rel_change_std\":" << json_number(s.static_mean_rel_change_std)
    << ",\"flicker_hz\":" << json_number(s.flicker_hz) << ",\"flicker_amplitude_rel\":" << json_number(s.flicker_amplitude_rel)
    << ",\"flicker_floor_rel\":" << json_number(s.flicker_floor_rel)
    << ",\"flicker_significant\":" << (s.flicker_significant ? "true" : "false")
    << ",\"vignetting\":" << json_number(s.vignetting) << ",\"corner_to_centre\":" << json_number(s.corner_to_centre)
    << ",\"median_interval_s\":" << json_number(s.median_interval_s) << ",\"jitter_std_s\":" << json_number(s.jitter_std_s)
    << ",\"capture_residuals\":" << s.capture_residuals << ",\"capture_jitter_std_s\":" << json_number(s.capture_jitter_std_s)
    << ",\"capture_jitter_period_fraction\":" << json_number(s.capture_jitter_period_fraction)
    << ",\"dropped\":" << s.dropped << ",\"dropped_rate\":" << json_number(s.dropped_rate) << ",\"repeated\":" << s.repeated
    << ",\"repeated_rate\":" << json_number(s.repeated_rate) << ",\"bursts\":" << s.bursts
    << ",\"disparity_offset_px\":" << (t.have_offset ? json_number(t.offset.offset_px) : std::string("null"))
    << ",\"disparity_offset_mad_px\":" << (t.have_offset ? json_number(t.offset.mad_px) : std::string("null"))
    << ",\"partly_stale\":" << s.partly_stale << ",\"partly_stale_rate\":" << json_number(s.partly_stale_rate)
    << ",\"stale_rows_mean\":" << json_number(s.stale_rows_mean)
    << ",\"row_timing_pairs\":" << s.row_timing_pairs << ",\"row_timing_split_std_intervals\":" << json_number(s.row_timing_split_std_intervals)
    << ",\"row_timing_split_beyond_fraction\":" << json_number(s.row_timing_split_beyond_fraction)
    << ",\"sharpness_pairs\":" << s.sharpness_pairs << ",\"sharpness_change_x\":" << json_number(s.sharpness_change_x)
    << ",\"sharpness_change_y\":" << json_number(s.sharpness_change_y)
    << ",\"median_texture_dn\":" << json_number(s.median_texture_dn)
    << ",\"textureless_frame_fraction\":" << json_number(s.textureless_frame_fraction)
    << ",\"textureless_column_fraction\":" << json_number(s.textureless_column_fraction) << "}";
  return o.str();
}

void run(const SensorStatsArgs& a) {
  const SensorStatsOptions& o = a.options;
  if (!(o.static_speed_m_s > 0.0) || !(o.static_rate_rad_s > 0.0) || o.static_min_frames < 2) {
    fail("sensor-stats", "--static-speed and --static-rate must be > 0 and --static-frames >= 2");
  }
  std::vector<TakeStats> takes;
  for (const std::string& d : a.dirs) takes.push_back(measure(d, o));
  if (a.json) {
    std::cout << "{\"takes\":[";
    for (std::size_t k = 0; k < takes.size(); ++k) std::cout << (k ? "," : "") << to_json(takes[k]);
    std::cout << "]}\n";
    return;
  }
  for (const TakeStats& t : takes) print_text(t, o);
}

}  // namespace

void add_sensor_stats_command(CLI::App& app) {
  auto args = std::make_shared<SensorStatsArgs>();
  CLI::App* sub = app.add_subcommand("sensor-stats", "Camera noise, gain, vignetting, stamps, disparity offset and texture of takes");
  sub->add_option("dirs", args->dirs, "Take folders (stereo-board layout with position.dat)")->required();
  sub->add_flag("--json", args->json, "JSON: {\"takes\":[{...}, ...]}");
  sub->add_option("--static-speed", args->options.static_speed_m_s, "At rest below this OptiTrack speed [m/s] (default 0.05)");
  sub->add_option("--static-rate", args->options.static_rate_rad_s, "... and this body rate [rad/s] (default 0.1)");
  sub->add_option("--static-frames", args->options.static_min_frames, "... for at least this many frames (default 3)");
  sub->callback([args] { run(*args); });
}

}  // namespace edgeflight::offline
