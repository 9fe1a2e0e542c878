// `efctl flow`: EdgeFlow over a recorded sequence, or over two raw histograms.
#include <CLI/CLI.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/edgeflow/board_file.hpp"
#include "edgeflight/offline/cli_util.hpp"
#include "edgeflight/offline/config_file.hpp"
#include "edgeflight/offline/flow_run.hpp"
#include "edgeflight/offline/histograms.hpp"
#include "edgeflight/offline/commands.hpp"

namespace edgeflight::offline {
namespace {

struct FlowArgs {
  std::string dir;
  std::string csv;
  bool json = false;
  std::string config;
  std::string board;
  bool print_config = false;
  std::optional<double> disparity_offset;
  std::string calibrate_height;
  int calibrate_frames = 10;
  std::optional<double> height;
  std::string stamps;
  std::string side_by_side = "auto";
  std::vector<std::string> histograms;
  std::optional<int> half_window;
  std::optional<int> search;
  std::string fit = "trimmed";
};

void run_histograms(const FlowArgs& a) {
  std::vector<edgeflow::HistValue> prev, cur;
  std::string err;
  if (!read_histogram_file(a.histograms[0], prev, err) || !read_histogram_file(a.histograms[1], cur, err)) fail("flow", err);
  HistogramMatch m;
  edgeflow::Config defaults;
  if (!match_histograms(prev, cur, a.half_window.value_or(defaults.half_window), a.search.value_or(defaults.search),
                        defaults.subpixel, m, err,
                        a.fit == "ols" ? edgeflow::LineFitKind::kOls : edgeflow::LineFitKind::kTrimmed)) {
    fail("flow", err);
  }
  std::cout << (a.json ? histogram_match_json(m) : histogram_match_text(m));
}

std::string summary_json(const dataset::Sequence& seq, const FlowRunStats& st, double offset_px,
                         const CalibrationResult* cal, const std::vector<FlowRow>& rows) {
  std::ostringstream os;
  os << "{\"dir\":" << json_string(seq.dir) << ",\"layout\":" << json_string(dataset::to_string(seq.layout))
     << ",\"frames\":" << st.frames << ",\"processed\":" << st.processed << ",\"skipped_repeated\":" << st.skipped_repeated
     << ",\"skipped_stamp\":" << st.skipped_stamp << ",\"corrupted\":" << st.corrupted << ",\"flow_valid\":" << st.flow_valid
     << ",\"height_valid\":" << st.height_valid << ",\"mean_compute_us\":" << json_number(st.mean_compute_us)
     << ",\"disparity_offset_px\":" << json_number(offset_px);
  if (cal != nullptr) {
    os << ",\"calibration\":{\"valid\":" << (cal->valid ? "true" : "false") << ",\"offset_px\":" << json_number(cal->offset_px)
       << ",\"mad_px\":" << json_number(cal->mad_px) << ",\"used\":" << cal->used << "}";
  }
  os << ",\"rows\":[";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const FlowRow& r = rows[i];
    const edgeflow::FlowResult& f = r.result;
    const auto opt = [](bool v, double x) { return v ? json_number(x) : std::string("null"); };
    os << (i ? "," : "") << "{\"t\":" << json_number(r.t_s) << ",\"processed\":" << (r.processed ? "true" : "false")
       << ",\"flow_x_px\":" << opt(r.processed && f.flow_x_valid, f.flow_x_px)
       << ",\"flow_y_px\":" << opt(r.processed && f.flow_y_valid, f.flow_y_px)
       << ",\"div_x\":" << opt(r.processed && f.flow_x_valid, f.div_x) << ",\"div_y\":" << opt(r.processed && f.flow_y_valid, f.div_y)
       << ",\"height_m\":" << opt(r.processed && f.height_valid, f.height_m) << ",\"vx_m_s\":" << opt(r.vx_valid, r.vx_m_s)
       << ",\"vy_m_s\":" << opt(r.vy_valid, r.vy_m_s) << ",\"quality_x\":" << json_number(r.processed ? f.quality_x : 0.0)
       << ",\"quality_y\":" << json_number(r.processed ? f.quality_y : 0.0) << ",\"horizon_x\":" << f.horizon_x
       << ",\"horizon_y\":" << f.horizon_y << ",\"compute_us\":" << opt(r.processed, r.compute_us) << "}";
  }
  os << "]}\n";
  return os.str();
}

void run_sequence(const FlowArgs& a) {
  dataset::SequenceOptions so;
  so.stamps_file = a.stamps;
  if (a.side_by_side != "auto") so.side_by_side = parse_side_by_side("flow", a.side_by_side);
  dataset::Sequence seq;
  std::string err;
  if (!dataset::open_sequence(a.dir, so, seq, err)) fail("flow", err);
  if (a.side_by_side != "auto" && seq.layout == dataset::Layout::kStereoBoard &&
      so.side_by_side != dataset::SideBySide::kLeftIsRightHalf) {
    fail("flow", "--side-by-side does not apply to the stereo-board layout (its left camera is the right half)");
  }

  FlowRunOptions opt;
  try {
    if (!a.config.empty()) apply_config_file(a.config, opt.config);
    if (!a.board.empty()) edgeflow::apply_board_file(a.board, opt.config);
    if (a.half_window) opt.config.half_window = *a.half_window;
    if (a.search) opt.config.search = *a.search;
    if (a.disparity_offset) opt.config.disparity_offset_px = *a.disparity_offset;
    int w = 0, h = 0;
    if (!sequence_image_size(seq, w, h, err)) fail("flow", err);
    fit_config_to_size(opt.config, w, h);
    opt.config.validate();
  } catch (const CLI::Error&) {
    throw;
  } catch (const std::exception& e) {
    fail("flow", e.what());
  }
  if (a.print_config) {
    std::cout << config_yaml(opt.config);
    return;
  }
  opt.fixed_height_m = a.height;
  if (a.height && !(*a.height > 0.0 && std::isfinite(*a.height))) fail("flow", "--height must be a positive number of metres");

  std::optional<CalibrationResult> cal;
  if (!a.calibrate_height.empty()) {
    if (!seq.stereo()) fail("flow", "--calibrate-height needs a stereo sequence");
    if (a.calibrate_height == "optitrack") {
      if (seq.optitrack_path.empty()) fail("flow", "--calibrate-height optitrack: no position.dat in " + seq.dir);
      dataset::OptiTrackTrack track;
      if (!dataset::read_optitrack(seq.optitrack_path, {}, track, err)) fail("flow", err);
      cal = calibrate_from_optitrack(seq, opt.config, track);
    } else {
      double h = 0.0;
      std::istringstream ss(a.calibrate_height);
      if (!(ss >> h) || !ss.eof() || !(h > 0.0) || !std::isfinite(h)) {
        fail("flow", "--calibrate-height '" + a.calibrate_height + "' is neither a positive height [m] nor 'optitrack'");
      }
      if (a.calibrate_frames < 1) fail("flow", "--calibrate-frames must be >= 1");
      cal = calibrate_known_height(seq, opt.config, h, a.calibrate_frames);
    }
    if (!cal->valid) fail("flow", "disparity-offset calibration failed (no frame with a valid stereo match)");
    opt.config.disparity_offset_px = cal->offset_px;
  }

  Progress progress("flow");
  opt.progress = [&progress](std::size_t d, std::size_t t) { progress.update(d, t); };
  FlowRunStats st;
  std::vector<FlowRow> rows;
  try {
    rows = run_flow(seq, opt, st);
  } catch (const std::exception& e) {
    fail("flow", e.what());
  }
  opt.progress = nullptr;
  progress.finish();

  if (!a.csv.empty()) {
    std::ofstream f(a.csv);
    if (!f) fail("flow", a.csv + ": cannot open for writing");
    write_flow_csv(f, rows);
    if (!f) fail("flow", a.csv + ": write failed");
  }
  if (a.json) {
    std::cout << summary_json(seq, st, opt.config.disparity_offset_px, cal ? &*cal : nullptr, rows);
  } else if (a.csv.empty()) {
    write_flow_csv(std::cout, rows);
  }
  std::ostringstream s;
  s << "efctl flow: " << seq.dir << " (" << dataset::to_string(seq.layout) << "): " << st.frames << " images, " << st.processed
    << " processed, skipped " << st.skipped_repeated << " repeated / " << st.skipped_stamp << " bad stamp / " << st.corrupted
    << " corrupted; flow valid " << st.flow_valid << ", height valid " << st.height_valid << "; disparity offset "
    << opt.config.disparity_offset_px << " px";
  if (cal) {
    s << " (calibrated from " << cal->used << " frames, MAD " << cal->mad_px << " px)";
  } else if (!a.board.empty() && !a.disparity_offset) {
    s << " (board file " << a.board << ")";
  }
  s << "; mean compute " << st.mean_compute_us << " us/frame";
  std::cerr << s.str() << '\n';
  if (!st.first_error.empty()) std::cerr << "efctl flow: first corrupted frame: " << st.first_error << '\n';
}

}  // namespace

void add_flow_command(CLI::App& app) {
  auto args = std::make_shared<FlowArgs>();
  CLI::App* sub = app.add_subcommand("flow", "Run EdgeFlow over a recorded sequence (or match two histograms)");
  auto* dir = sub->add_option("dir", args->dir, "Sequence folder (stereo-board layout, or images + stamps file)");
  sub->add_option("--csv", args->csv, "Write the per-image CSV here (default: stdout unless --json)");
  sub->add_flag("--json", args->json, "Print JSON (summary + rows, or the histogram match)");
  sub->add_option("--config", args->config, "YAML file with EdgeFlow Config keys");
  sub->add_option("--board", args->board,
                  "Board calibration file (efctl calibrate stereo -o FILE), applied over the defaults and --config");
  sub->add_flag("--print-config", args->print_config,
                "print the EdgeFlow configuration in force (after --config, --board, options and the image size) and exit");
  sub->add_option("--disparity-offset", args->disparity_offset, "Stereo disparity offset [px] subtracted from the raw disparity");
  sub->add_option("--calibrate-height", args->calibrate_height,
                  "Estimate the disparity offset: H = known height [m] of the first frames, or 'optitrack'");
  sub->add_option("--calibrate-frames", args->calibrate_frames, "Frames used by --calibrate-height H (default 10)");
  sub->add_option("--height", args->height, "Height [m] for vx/vy when stereo height is unavailable (mono)");
  sub->add_option("--stamps", args->stamps, "Stamps file of a generic folder (default stamps.txt / times.txt)");
  sub->add_option("--side-by-side", args->side_by_side,
                  "Generic folder images hold two cameras: none | left-left (left camera = left half) | left-right");
  auto* hist = sub->add_option("--histograms", args->histograms, "Match two histogram text files PREV CUR")->expected(2);
  sub->add_option("--half-window", args->half_window, "SAD half window W (default 9)");
  sub->add_option("--search", args->search, "Search range D (default 10)");
  sub->add_option("--fit", args->fit, "with --histograms: ols (the paper's least-squares line) or trimmed (default)")
      ->check(CLI::IsMember({"ols", "trimmed"}));
  hist->excludes(dir);
  sub->callback([args] {
    if (!args->histograms.empty()) {
      run_histograms(*args);
    } else if (args->dir.empty()) {
      fail("flow", "a sequence folder DIR or --histograms PREV CUR is required");
    } else {
      run_sequence(*args);
    }
  });
}

void add_commands(CLI::App& app) {
  add_flow_command(app);
  add_eval_command(app);
  add_sensor_stats_command(app);
  add_calibrate_command(app);
}

}  // namespace edgeflight::offline
