// `efctl eval DIR... [--csv OUT] [--plot OUT.png|.svg|.pdf] [--json] [--no-lk] [--config YAML]
//             [--controller-config YAML] [--board FILE] [--method edgeflow|paper|all]
//             [--calibration session|own] [--session A,B]... [--sessions FILE] [--ablation]
//             [--simulate [--sim-config YAML]]`
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <filesystem>
#include <sstream>

#include <unistd.h>

#include "edgeflight/edgeflow/board_file.hpp"
#include "edgeflight/offline/cli_util.hpp"
#include "edgeflight/offline/config_file.hpp"
#include "edgeflight/offline/eval.hpp"
#include "edgeflight/offline/eval_stack.hpp"
#include "edgeflight/offline/commands.hpp"
#include "edgeflight/offline/ablation.hpp"
#include "edgeflight/offline/paper_method.hpp"
#include "edgeflight/offline/protocol.hpp"
#include "edgeflight/offline/simulate.hpp"
#include "edgeflight/plot/plot.hpp"

namespace edgeflight::offline {
namespace {

struct EvalArgs {
  std::vector<std::string> dirs;
  std::string csv;
  std::string plot;
  std::string config;
  std::string controller_config;
  std::string board;
  bool print_config = false;
  bool json = false;
  bool no_lk = false;
  bool simulate = false;
  std::string sim_config;
  std::string keep_rendered;
  std::optional<double> disparity_offset_px;
  bool stack = false;
  int domain = StackOptions{}.domain;
  std::string method = "all";
  std::string calibration = "session";
  std::vector<std::string> session;
  std::string sessions_file;
  double calibration_window_s = 10.0;
  bool ablation = false;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

std::string table_row(const std::string& take, int frames, const std::string& method, const AxisMetrics& m, double us) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-8s %6d  %-17s %8.4f %8.4f %8.4f %8.4f %10s\n", take.c_str(), frames, method.c_str(),
                m.mse_x, m.mse_y, m.nmxm_x, m.nmxm_y, std::isfinite(us) ? fmt("%.1f", us).c_str() : "-");
  return buf;
}

int filtered_valid_frames(const TakeResult& t, const FilteredSeries& f) {
  int n = 0;
  for (std::size_t i = 0; i < t.common.size() && i < f.valid.size(); ++i) n += t.common[i] && f.valid[i];
  return n;
}

// The live stack's row under the offline filtered row it must agree with.
std::string stack_row(const TakeResult& t, const StackRun& s) {
  return table_row(t.name, t.common_frames - s.missing_common, "stack (controller, live DDS)", s.velocity.metrics, NAN);
}

std::string stack_pooled_row(const std::vector<TakeResult>& takes, const std::vector<StackRun>& stacks) {
  int frames = 0;
  for (std::size_t k = 0; k < takes.size() && k < stacks.size(); ++k) frames += takes[k].common_frames - stacks[k].missing_common;
  return table_row("pooled", frames, "stack (controller, live DDS)", pooled_stack_metrics(takes, stacks), NAN);
}

std::string stack_notes(const std::vector<TakeResult>& takes, const std::vector<StackRun>& stacks, int domain) {
  std::ostringstream os;
  os << "# stack: hw_bridge dataset -> edgeflow_service (node.use_gyro false, eval's EdgeFlow config and offset) -> "
        "controller_service over DDS domain "
     << domain << ", control/velocity recorded by efctl record and joined to frames by source_stamp_ns\n";
  const auto rel = [](double live, double off) { return fmt("%+.3f %%", 100.0 * (live - off) / off); };
  for (std::size_t k = 0; k < takes.size() && k < stacks.size(); ++k) {
    const AxisMetrics& live = stacks[k].velocity.metrics;
    const AxisMetrics& off = takes[k].edgeflow_filtered.metrics;
    os << "# " << takes[k].name << ": stack vs " << takes[k].edgeflow.name << " filtered MSE x " << rel(live.mse_x, off.mse_x) << ", y "
       << rel(live.mse_y, off.mse_y) << "; " << stacks[k].published << " estimates recorded, " << stacks[k].matched
       << " on a frame stamp, " << stacks[k].missing_common << " of the " << takes[k].common_frames
       << " scored frames without one\n";
  }
  return os.str();
}

std::string metrics_json(const AxisMetrics& m, double us) {
  return "{\"mse_x\":" + json_number(m.mse_x) + ",\"mse_y\":" + json_number(m.mse_y) + ",\"nmxm_x\":" + json_number(m.nmxm_x) +
         ",\"nmxm_y\":" + json_number(m.nmxm_y) + ",\"compute_us\":" + json_number(us) + "}";
}

void write_csv(const std::string& path, const std::vector<TakeResult>& takes) {
  std::ofstream f(path);
  if (!f) fail("eval", path + ": cannot open for writing");
  f << "take,t,gt_valid,gt_vx_m_s,gt_vy_m_s,gt_height_m,ef_valid,ef_vx_m_s,ef_vy_m_s,ef_height_m,lk_valid,lk_vx_m_s,lk_vy_m_s,used"
       ",ef_filtered_valid,ef_filtered_vx_m_s,ef_filtered_vy_m_s,lk_filtered_valid,lk_filtered_vx_m_s,lk_filtered_vy_m_s\n";
  const auto opt = [](bool ok, double v) { return ok && std::isfinite(v) ? fmt("%.5f", v) : std::string(); };
  for (const TakeResult& t : takes) {
    for (std::size_t i = 0; i < t.t_s.size(); ++i) {
      const bool lk = t.have_lk && t.lk.valid[i];
      f << t.name << ',' << fmt("%.6f", t.t_s[i]) << ',' << int(t.gt_valid[i]) << ',' << opt(t.gt_valid[i], t.gt_x[i]) << ','
        << opt(t.gt_valid[i], t.gt_y[i]) << ',' << opt(true, t.gt_height_m[i]) << ',' << int(t.edgeflow.valid[i]) << ','
        << opt(t.edgeflow.valid[i], t.edgeflow.vx[i]) << ',' << opt(t.edgeflow.valid[i], t.edgeflow.vy[i]) << ','
        << opt(true, t.ef_height_m[i]) << ',' << int(lk) << ',' << opt(lk, t.have_lk ? t.lk.vx[i] : 0.0) << ','
        << opt(lk, t.have_lk ? t.lk.vy[i] : 0.0) << ',' << int(t.common[i]);
      // Values wherever an estimate was published; *_filtered_valid is the controller's flag.
      const bool ef_p = t.edgeflow_filtered.valid[i];
      const bool lk_p = t.have_lk && t.lk_filtered.valid[i];
      f << ',' << int(ef_p && t.ef_filter_run.valid[i]) << ',' << opt(ef_p, t.edgeflow_filtered.vx[i]) << ','
        << opt(ef_p, t.edgeflow_filtered.vy[i]) << ',' << int(lk_p && t.lk_filter_run.valid[i]) << ','
        << opt(lk_p, lk_p ? t.lk_filtered.vx[i] : 0.0) << ',' << opt(lk_p, lk_p ? t.lk_filtered.vy[i] : 0.0) << '\n';
    }
  }
  if (!f) fail("eval", path + ": write failed");
}

void write_plot(const std::string& path, const std::vector<TakeResult>& takes) {
  plot::Figure fig;
  fig.title = "EdgeFlow vs Lucas-Kanade vs OptiTrack (image axes)";
  fig.width_px = 1200;
  fig.panel_height_px = 230;
  const auto series = [](const TakeResult& t, const std::vector<double>& v, const std::vector<std::uint8_t>& ok,
                         const std::string& label, plot::Color c, double width_px) {
    plot::Series s{label, {}, {}, c, width_px};
    for (std::size_t i = 0; i < t.t_s.size(); ++i) {
      s.x.push_back(t.t_s[i]);
      s.y.push_back(ok[i] ? v[i] : NAN);
    }
    return s;
  };
  for (const TakeResult& t : takes) {
    for (int axis = 0; axis < 2; ++axis) {
      plot::Panel p;
      p.title = t.name + (axis == 0 ? ": v_x" : ": v_y");
      p.y_label = axis == 0 ? "v_x [m/s]" : "v_y [m/s]";
      p.x_label = "time [s]";
      p.series.push_back(series(t, axis == 0 ? t.gt_x : t.gt_y, t.gt_valid, "OptiTrack", plot::kBlack, 2));
      if (t.have_lk) p.series.push_back(series(t, axis == 0 ? t.lk.vx : t.lk.vy, t.common, "Lucas-Kanade", plot::kOrange, 1));
      p.series.push_back(series(t, axis == 0 ? t.edgeflow.vx : t.edgeflow.vy, t.common, "EdgeFlow", plot::kBlue, 1));
      fig.panels.push_back(std::move(p));
    }
  }
  std::string err;
  if (!plot::write_figure(path, fig, err)) fail("eval", err);
}


// Runs `per_take(k)` for every take folder with the progress bar; a failure is one line and exit 1.
template <class F>
void for_each_take(const std::vector<std::string>& dirs, const char* label, F per_take) {
  Progress progress(label);
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    progress.update(k, dirs.size());
    try {
      per_take(k);
    } catch (const CLI::Error&) {
      throw;
    } catch (const std::exception& e) {
      fail("eval", e.what());
    }
  }
  progress.update(dirs.size(), dirs.size());
  progress.finish();
}

// Real and simulated scores of one axis: MSE, NMXM, normalised MSE (MSE / mean(truth^2)).
struct AxisScore {
  double mse = NAN, nmxm = NAN, nmse = NAN;
};
AxisScore axis_score(const TakeResult& t, int axis) {
  const AxisMetrics& m = t.edgeflow.metrics;
  const auto ms = truth_mean_square(t);
  AxisScore s;
  s.mse = axis == 0 ? m.mse_x : m.mse_y;
  s.nmxm = axis == 0 ? m.nmxm_x : m.nmxm_y;
  s.nmse = ms[static_cast<std::size_t>(axis)] > 0.0 ? s.mse / ms[static_cast<std::size_t>(axis)] : NAN;
  return s;
}
std::string score_json(const AxisScore& s) {
  return "{\"mse\":" + json_number(s.mse) + ",\"nmxm\":" + json_number(s.nmxm) + ",\"nmse\":" + json_number(s.nmse) + "}";
}

// Removes the rendered take when the comparison is done (or failed), unless it is kept.
struct TempDir {
  std::filesystem::path path;
  bool keep = false;
  ~TempDir() {
    if (keep) return;
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

void run_simulate(const EvalArgs& a, const EvalOptions& opt) {
  sim::SimConfig sc;
  try {
    if (!a.sim_config.empty()) apply_sim_config_file(a.sim_config, sc);
  } catch (const std::exception& e) {
    fail("eval", e.what());
  }
  EvalOptions sim_opt = opt;
  sim_opt.sequence = simulated_sequence_options();
  sim_opt.fit_latency = true;  // the simulated take's own measurement: it should find what was rendered
  struct Pair {
    TakeResult real, sim;
    SimulatedTake rendered;
  };
  std::vector<Pair> pairs;
  for_each_take(a.dirs, "eval --simulate", [&](std::size_t k) {
    TempDir tmp{a.keep_rendered.empty() ? std::filesystem::temp_directory_path() /
                                              ("efctl-eval-sim-" + std::to_string(::getpid()) + "-" + std::to_string(k))
                                        : std::filesystem::path(a.keep_rendered) /
                                              take_name(a.dirs[k]),
                !a.keep_rendered.empty()};
    Pair p;
    EvalOptions real_opt = opt;
    real_opt.fit_latency = true;
    p.real = evaluate_take(a.dirs[k], real_opt);
    // The board's heading on the tracked body differs between sessions: the camera is mounted
    // as the real take's fitted image-axis mapping says (a rotation by angle a: mount yaw -a),
    // with the heading convention that fitted best (yaw sign s: body yaw = -s * logged yaw).
    sim::SimConfig take_config = sc;
    sim::TrajectoryOptions to;
    if (!p.real.mapping.reflected) take_config.camera.mount_rpy_rad[2] = -p.real.mapping.angle_rad;
    to.yaw_sign = -p.real.yaw_sign;
    // ... and its frames are exposed as long before their stamps as the real take's were.
    if (p.real.latency.valid) to.stamp_latency_s = p.real.latency.latency_s;
    p.rendered = render_take(a.dirs[k], take_config, to, tmp.path.string());
    p.sim = evaluate_take(tmp.path.string(), sim_opt);
    p.sim.name = p.real.name;
    pairs.push_back(std::move(p));
  });
  std::ostringstream os;
  const char* axes[2] = {"vx", "vy"};
  if (a.json) {
    os << "{\"seed\":" << sc.seed << ",\"takes\":[";
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const Pair& p = pairs[k];
      os << (k ? "," : "") << "{\"take\":" << json_string(p.real.name)
         << ",\"real_mapping_reflected\":" << (p.real.mapping.reflected ? "true" : "false")
         << ",\"stamp_delay_s\":{\"real\":" << (p.real.latency.valid ? json_number(p.real.latency.latency_s) : std::string("null"))
         << ",\"sim\":" << (p.sim.latency.valid ? json_number(p.sim.latency.latency_s) : std::string("null")) << "}"
         << ",\"frames\":{\"real\":" << p.real.common_frames
         << ",\"sim\":" << p.sim.common_frames << "}";
      for (int axis = 0; axis < 2; ++axis) {
        os << ",\"" << axes[axis] << "\":{\"real\":" << score_json(axis_score(p.real, axis))
           << ",\"sim\":" << score_json(axis_score(p.sim, axis)) << "}";
      }
      os << "}";
    }
    os << "]}\n";
  } else {
    os << "take     axis  frames real/sim   MSE real    MSE sim  sim/real   NMXM real  NMXM sim   nMSE real  nMSE sim\n";
    char buf[256];
    for (const Pair& p : pairs) {
      for (int axis = 0; axis < 2; ++axis) {
        const AxisScore r = axis_score(p.real, axis), s = axis_score(p.sim, axis);
        std::snprintf(buf, sizeof(buf), "%-8s %-4s  %5d/%-5d   %9.5f  %9.5f  %8.2f   %9.3f  %8.3f   %9.3f  %8.3f\n",
                      p.real.name.c_str(), axes[axis], p.real.common_frames, p.sim.common_frames, r.mse, s.mse,
                      s.mse / r.mse, r.nmxm, s.nmxm, r.nmse, s.nmse);
        os << buf;
      }
    }
    os << "\n# simulated: the take's OptiTrack poses at its frame stamps over the simulator's scene (seed " << sc.seed
       << (a.sim_config.empty() ? ", default config" : ", " + a.sim_config) << "); scored like the real take\n";
    for (const Pair& p : pairs) {
      os << "# " << p.real.name << ": disparity offset real " << fmt("%.3f", p.real.disparity_offset_px) << " px, sim "
         << fmt("%.3f", p.sim.disparity_offset_px) << " px; axis mapping real "
         << (p.real.mapping.reflected ? "reflection " : "rotation ") << fmt("%.1f", p.real.mapping.angle_rad * 180.0 / M_PI)
         << " deg (yaw sign " << p.real.yaw_sign << "), sim " << (p.sim.mapping.reflected ? "reflection " : "rotation ")
         << fmt("%.1f", p.sim.mapping.angle_rad * 180.0 / M_PI) << " deg (yaw sign " << p.sim.yaw_sign << "); "
         << p.rendered.frames << " frames rendered, " << p.rendered.frames_held << " from a held pose (no tracking), "
         << p.rendered.frames_repeated << " repeats of the previous frame; stamp delay real "
         << (p.real.latency.valid ? fmt("%.2f", p.real.latency.latency_s) + " s (correlation " + fmt("%.3f", p.real.latency.correlation) +
                                        ", at 0 s " + fmt("%.3f", p.real.latency.correlation_at_zero) + ")"
                                  : std::string("not measured (too few frames), rendered at 0 s"))
         << ", sim " << (p.sim.latency.valid ? fmt("%.2f", p.sim.latency.latency_s) + " s" : std::string("not measured")) << "\n";
      if (p.real.mapping.reflected) {
        os << "# " << p.real.name << ": the real mapping is a reflection, which no camera mount gives: the simulated "
              "camera keeps the default heading, so its image axes are not the real take's\n";
      }
    }
  }
  std::cout << os.str();
}

CalibrationProtocol protocol_of(const EvalArgs& a) {
  return a.calibration == "own" ? CalibrationProtocol::kOwn : CalibrationProtocol::kSession;
}

// --session lists, else --sessions FILE, else a sessions.txt beside the takes (each folder read once).
Sessions sessions_of(const EvalArgs& a) {
  Sessions s;
  for (const std::string& text : a.session) s.push_back(parse_session(text));
  if (!a.sessions_file.empty()) {
    const Sessions f = read_sessions_file(a.sessions_file);
    s.insert(s.end(), f.begin(), f.end());
  }
  if (a.session.empty() && a.sessions_file.empty()) {
    std::vector<std::filesystem::path> seen;
    for (const std::string& d : a.dirs) {
      std::filesystem::path folder = std::filesystem::path(d).lexically_normal();
      if (folder.filename().empty()) folder = folder.parent_path();
      const std::filesystem::path file = folder.parent_path() / "sessions.txt";
      if (std::find(seen.begin(), seen.end(), file) != seen.end()) continue;
      seen.push_back(file);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(file, ec)) continue;
      const Sessions f = read_sessions_file(file.string());
      s.insert(s.end(), f.begin(), f.end());
    }
  }
  check_sessions(s);
  return s;
}

ProtocolEvaluator make_protocol(const EvalArgs& a, const EvalOptions& opt) {
  return ProtocolEvaluator(opt, protocol_of(a), sessions_of(a), a.dirs, a.calibration_window_s);
}

void run_eval(const EvalArgs& a) {
  EvalOptions opt;
  const bool paper_only = a.method == "paper";
  opt.run_lk = !a.no_lk;
  opt.disparity_offset_px = a.disparity_offset_px;
  if (opt.run_lk && !lk_available()) {
    std::cerr << "eval: the Lucas-Kanade baseline is not built into this program (ef_baselines needs OpenCV: "
                 "./edgeflight setup --with-baselines, then configure again with -DEDGEFLIGHT_BUILD_BASELINES=ON "
                 "and build); comparing EdgeFlow alone (--no-lk: no notice)\n";
  }
  edgeflow::BoardInfo board;
  try {
    if (!a.config.empty()) apply_config_file(a.config, opt.config);
    if (!a.controller_config.empty()) apply_controller_config_file(a.controller_config, opt.filtered.controller);
    if (!a.board.empty()) {
      board = edgeflow::apply_board_file(a.board, opt.config);
      if (!opt.disparity_offset_px) opt.disparity_offset_px = opt.config.disparity_offset_px;
    }
  } catch (const std::exception& e) {
    fail("eval", e.what());
  }
  if (paper_only) opt.config = paper_method_config(opt.config);
  if (a.print_config) {
    std::cout << config_yaml(opt.config);
    return;
  }
  if (a.simulate) {
    run_simulate(a, opt);  // the configured method alone, real vs simulated
    return;
  }
  if (a.method == "all" && !a.ablation) opt.paper_config = paper_method_config(opt.config);
  std::optional<ProtocolEvaluator> protocol;
  try {
    protocol.emplace(make_protocol(a, opt));
    if (a.ablation) {
      std::cout << ablation_table(a.dirs, opt, protocol_of(a), sessions_of(a), a.calibration_window_s);
      return;
    }
  } catch (const CLI::Error&) {
    throw;
  } catch (const std::exception& e) {
    fail("eval", e.what());
  }
  std::vector<TakeResult> takes;
  for_each_take(a.dirs, "eval", [&](std::size_t k) {
    takes.push_back(protocol->evaluate(a.dirs[k]));
    if (paper_only) takes.back().edgeflow.name = "Paper";
  });
  std::vector<StackRun> stacks;
  if (a.stack) {
    const StackOptions so{a.domain, 1.0, {}, a.controller_config};
    for_each_take(a.dirs, "eval --stack", [&](std::size_t k) { stacks.push_back(run_stack_take(takes[k], opt, so)); });
  }
  const bool lk = !takes.empty() && takes[0].have_lk;
  const bool paper = !takes.empty() && takes[0].have_paper;
  const std::string main_key = paper_only ? "paper" : "edgeflow";
  std::ostringstream os;
  if (a.json) {
    os << "{\"takes\":[";
    for (std::size_t k = 0; k < takes.size(); ++k) {
      const TakeResult& t = takes[k];
      os << (k ? "," : "") << "{\"take\":" << json_string(t.name) << ",\"frames\":" << t.t_s.size()
         << ",\"common_frames\":" << t.common_frames << ",\"disparity_offset_px\":" << json_number(t.disparity_offset_px)
         << ",\"mapping\":{\"angle_deg\":" << json_number(t.mapping.angle_rad * 180.0 / M_PI)
         << ",\"reflected\":" << (t.mapping.reflected ? "true" : "false") << ",\"yaw_sign\":" << t.yaw_sign
         << ",\"m\":[[" << json_number(t.mapping.m[0][0]) << "," << json_number(t.mapping.m[0][1]) << "],["
         << json_number(t.mapping.m[1][0]) << "," << json_number(t.mapping.m[1][1]) << "]]}"
         << ",\"calibration\":" << json_string(t.calibration) << ",\"scored_from_s\":" << json_number(t.scored_from_s)
         << ",\"" << main_key << "\":" << metrics_json(t.edgeflow.metrics, t.edgeflow.mean_compute_us)
         << ",\"" << main_key << "_filtered\":" << metrics_json(t.edgeflow_filtered.metrics, NAN)
         << ",\"" << main_key << "_filtered_valid_frames\":" << filtered_valid_frames(t, t.ef_filter_run);
      if (!stacks.empty()) os << ",\"stack\":" << metrics_json(stacks[k].velocity.metrics, NAN);
      if (t.have_lk) os << ",\"lk\":" << metrics_json(t.lk.metrics, t.lk.mean_compute_us);
      if (t.have_lk) {
        os << ",\"lk_filtered\":" << metrics_json(t.lk_filtered.metrics, NAN)
           << ",\"lk_filtered_valid_frames\":" << filtered_valid_frames(t, t.lk_filter_run);
      }
      if (t.have_paper) os << ",\"paper\":" << metrics_json(t.paper.metrics, t.paper.mean_compute_us);
      os << "}";
    }
    os << "],\"pooled\":{\"" << main_key << "\":" << metrics_json(pooled_metrics(takes, false), NAN);
    os << ",\"" << main_key << "_filtered\":" << metrics_json(pooled_metrics(takes, &TakeResult::edgeflow_filtered), NAN);
    if (lk) os << ",\"lk\":" << metrics_json(pooled_metrics(takes, true), NAN);
    if (lk) os << ",\"lk_filtered\":" << metrics_json(pooled_metrics(takes, &TakeResult::lk_filtered), NAN);
    if (paper) os << ",\"paper\":" << metrics_json(pooled_metrics(takes, &TakeResult::paper), NAN);
    // Where each take's disparity offset came from.
    os << "},\"disparity_offset_source\":";
    if (a.disparity_offset_px) {
      os << "\"given\"";
    } else if (!a.board.empty()) {
      os << "{\"board_file\":" << json_string(a.board) << ",\"name\":" << json_string(board.name)
         << ",\"source\":" << json_string(board.source)
         << ",\"spread_px\":" << json_number(board.disparity_offset_spread_px) << "}";
    } else {
      os << json_string(a.calibration + " protocol (each take's \"calibration\")");
    }
    os << "}\n";
  } else {
    os << "take     frames  method               MSE_x    MSE_y   NMXM_x   NMXM_y  us/frame\n";
    int pooled_frames = 0;
    for (const TakeResult& t : takes) {
      if (t.have_lk) os << table_row(t.name, t.common_frames, "Lucas-Kanade", t.lk.metrics, t.lk.mean_compute_us);
      if (t.have_paper) os << table_row(t.name, t.common_frames, "Paper", t.paper.metrics, t.paper.mean_compute_us);
      os << table_row(t.name, t.common_frames, t.edgeflow.name, t.edgeflow.metrics, t.edgeflow.mean_compute_us);
      if (t.have_lk) os << table_row(t.name, t.common_frames, "LK filtered", t.lk_filtered.metrics, NAN);
      os << table_row(t.name, t.common_frames, t.edgeflow.name + " filtered", t.edgeflow_filtered.metrics, NAN);
      if (!stacks.empty()) os << stack_row(t, stacks[static_cast<std::size_t>(&t - takes.data())]);
      pooled_frames += t.common_frames;
    }
    if (lk) os << table_row("pooled", pooled_frames, "Lucas-Kanade", pooled_metrics(takes, true), NAN);
    const std::string main_name = takes.empty() ? "EdgeFlow" : takes[0].edgeflow.name;
    if (paper) os << table_row("pooled", pooled_frames, "Paper", pooled_metrics(takes, &TakeResult::paper), NAN);
    os << table_row("pooled", pooled_frames, main_name, pooled_metrics(takes, false), NAN);
    if (lk) os << table_row("pooled", pooled_frames, "LK filtered", pooled_metrics(takes, &TakeResult::lk_filtered), NAN);
    os << table_row("pooled", pooled_frames, main_name + " filtered", pooled_metrics(takes, &TakeResult::edgeflow_filtered), NAN);
    if (!stacks.empty()) os << stack_pooled_row(takes, stacks);
    os << "\n# per take: disparity offset (";
    if (a.disparity_offset_px) {
      os << "given";
    } else if (!a.board.empty()) {
      os << "board file " << a.board << ": " << board.source << ", MAD " << fmt("%.3f", board.disparity_offset_spread_px)
         << " px; its mapping ";
      if (board.mapping.frames > 0) {
        os << (board.mapping.reflected ? "reflection " : "rotation ") << fmt("%.1f", board.mapping.angle_deg) << " deg, yaw sign "
           << board.mapping.yaw_sign;
      } else {
        os << "not measured";
      }
    } else {
      os << "OptiTrack height";
    }
    os << "), image-axis mapping: " << a.calibration << " protocol\n";
    for (const TakeResult& t : takes) os << "# " << t.name << ": " << t.calibration << "\n";
    for (const TakeResult& t : takes) {
      os << "# " << t.name << ": offset " << fmt("%.3f", t.disparity_offset_px) << " px ("
         << (t.calibration_frames > 0 ? std::to_string(t.calibration_frames) + " frames"
                                      : std::string(a.disparity_offset_px ? "given"
                                                    : !a.board.empty()      ? "board file"
                                                                            : "its calibration take's"))
         << "); heading = R(" << (t.yaw_sign == 0 ? "none" : t.yaw_sign > 0 ? "+yaw" : "-yaw") << ") * (vX, vZ); "
         << (t.mapping.reflected ? "reflection" : "rotation") << " angle " << fmt("%.1f", t.mapping.angle_rad * 180.0 / M_PI)
         << " deg, M = [[" << fmt("%.3f", t.mapping.m[0][0]) << ", " << fmt("%.3f", t.mapping.m[0][1]) << "], ["
         << fmt("%.3f", t.mapping.m[1][0]) << ", " << fmt("%.3f", t.mapping.m[1][1]) << "]]; EdgeFlow alone "
         << fmt("%.1f", t.ef_mapping_angle_deg) << " deg";
      if (t.have_lk) os << ", LK alone " << fmt("%.1f", t.lk_mapping_angle_deg) << " deg";
      os << "; frames used " << t.common_frames << "/" << t.t_s.size();
      if (std::isfinite(t.scored_from_s)) os << " (scored from t = " << fmt("%.2f", t.scored_from_s) << " s)";
      os << "\n";
      os << "# " << t.name << ": filtered estimate flagged valid on " << filtered_valid_frames(t, t.ef_filter_run)
         << " (EdgeFlow)";
      if (t.have_lk) os << ", " << filtered_valid_frames(t, t.lk_filter_run) << " (LK)";
      os << " of the " << t.common_frames << " frames used\n";
    }
    os << "# filtered: controller_service's estimator (" << (a.controller_config.empty() ? "default configuration" : a.controller_config)
       << ", estimator.derotate " << (opt.filtered.controller.estimator.derotate ? "on" : "off")
       << ") over each method's per-frame flow, de-rotated with the take's derived gyro (OptiTrack body rates)\n";
    if (!stacks.empty()) os << stack_notes(takes, stacks, a.domain);
    if (!lk) os << "# Lucas-Kanade baseline not run (" << (lk_available() ? "--no-lk" : "not built: ef_baselines needs OpenCV") << ")\n";
  }
  std::cout << os.str();
  if (!a.csv.empty()) write_csv(a.csv, takes);
  if (!a.plot.empty()) write_plot(a.plot, takes);
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand("eval", "Compare EdgeFlow (and Lucas-Kanade) with OptiTrack on recorded takes");
  sub->add_option("dirs", args->dirs, "Take folders (stereo-board layout with position.dat)")->required();
  sub->add_option("--csv", args->csv, "Per-frame estimates and truth of every take");
  sub->add_option("--plot", args->plot, std::string("figure of estimate vs truth per take and axis: ") + plot::kFormatsText)
      ->check(plot::check_plot_path, "", "plot format")
      ->type_name("FILE");
  sub->add_option("--config", args->config, "YAML file with EdgeFlow Config keys");
  sub->add_option("--controller-config", args->controller_config,
                  "controller_service --config file for the filtered rows (default: controller_service's defaults)")
      ->type_name("FILE");
  sub->add_option("--board", args->board,
                  "Board calibration file (efctl calibrate stereo -o FILE), applied over the defaults and --config: "
                  "its disparity offset replaces the per-take calibration");
  sub->add_flag("--print-config", args->print_config, "print the EdgeFlow configuration in force and exit");
  sub->add_flag("--json", args->json, "Print the table as JSON");
  sub->add_flag("--no-lk", args->no_lk, "Skip the Lucas-Kanade baseline");
  sub->add_option("--method", args->method,
                  "edgeflow (the core as configured), paper (the paper's plain method alone), all (both rows, default)")
      ->check(CLI::IsMember({"edgeflow", "paper", "all"}));
  sub->add_option("--calibration", args->calibration,
                  "session (default): a take is calibrated (disparity offset, image-axis mapping) on another take of its "
                  "session, or on its own first --calibration-window seconds when alone; own: on all of its own truth")
      ->check(CLI::IsMember({"session", "own"}));
  sub->add_option("--session", args->session, "take folder names recorded in one session, e.g. take3,take4 (repeatable)")
      ->type_name("A,B");
  sub->add_option("--sessions", args->sessions_file,
                  "file with one session per line (take folder names); default: sessions.txt beside the takes, if any")
      ->check(CLI::ExistingFile);
  sub->add_option("--calibration-window", args->calibration_window_s,
                  "seconds at the start of a take alone in its session that calibrate it (not scored)")
      ->check(CLI::Range(0.5, 1e6));
  sub->add_flag("--ablation", args->ablation,
                "the paper's method and the full EdgeFlow, each addition switched on / off, scored per take and pooled "
                "with the calibration protocol (a Markdown table)");
  sub->add_option("--disparity-offset", args->disparity_offset_px,
                  "The board's disparity offset [px] calibrated elsewhere (efctl flow TAKE --calibrate-height); "
                  "default: calibrated by the --calibration protocol");
  auto* simulate = sub->add_flag("--simulate", args->simulate,
                                 "Also render each take's trajectory (its OptiTrack poses at its frame stamps) in the "
                                 "simulator and score EdgeFlow on it the same way: real vs simulated MSE, NMXM and "
                                 "normalised MSE per axis");
  sub->add_option("--sim-config", args->sim_config, "Simulator configuration (the hw_bridge sim --config layout) for --simulate")
      ->needs(simulate);
  sub->add_option("--keep-rendered", args->keep_rendered,
                  "with --simulate: write each rendered take into DIR/<take name> (stereo-board images as PGM, "
                  "stamps.txt, the take's position.dat) and keep it, to inspect or to run other tools on")
      ->needs(simulate);
  simulate->excludes("--csv")->excludes("--plot")->excludes("--ablation");
  sub->get_option("--ablation")->excludes("--csv")->excludes("--plot")->excludes("--json")->excludes("--method");
  auto* stack = sub->add_flag("--stack", args->stack,
                              "Also play each take through hw_bridge dataset -> edgeflow_service -> controller_service "
                              "over DDS, record control/velocity and score it beside the EdgeFlow filtered row "
                              "(programs from EF_BIN_DIR, else beside efctl)");
  sub->add_option("--domain", args->domain, "DDS domain of the --stack runs")->capture_default_str()->check(CLI::Range(0, 232))
      ->needs(stack);
  stack->excludes(simulate)->excludes("--ablation");
  sub->callback([args] { run_eval(*args); });
}

}  // namespace edgeflight::offline
