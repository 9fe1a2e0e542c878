#include "edgeflight/offline/simulate.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "edgeflight/config/yaml.hpp"
#include "edgeflight/dataset/image_io.hpp"
#include "edgeflight/sim/trajectory.hpp"

namespace edgeflight::offline {
namespace fs = std::filesystem;
namespace {

// Writes each delivered frame as N.pgm (right camera | left camera).
struct FolderSink : sim::SimulatorSink {
  std::string dir;
  std::vector<std::string> names;
  dataset::GrayImage img;
  std::string error;
  void on_frame(const sim::StereoFrameView& f) override {
    if (!error.empty()) return;
    img.width = 2 * f.width_px;
    img.height = f.height_px;
    img.pixels.resize(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
    for (int y = 0; y < f.height_px; ++y) {
      const auto row = static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width);
      const auto src = static_cast<std::size_t>(y) * static_cast<std::size_t>(f.width_px);
      std::copy(f.right + src, f.right + src + f.width_px, img.pixels.begin() + static_cast<std::ptrdiff_t>(row));
      std::copy(f.left + src, f.left + src + f.width_px, img.pixels.begin() + static_cast<std::ptrdiff_t>(row + f.width_px));
    }
    const std::string name = std::to_string(names.size() + 1) + ".pgm";
    if (!dataset::write_pgm((fs::path(dir) / name).string(), img, error)) return;
    names.push_back(name);
  }
};

}  // namespace

dataset::SequenceOptions simulated_sequence_options() {
  dataset::SequenceOptions o;
  o.side_by_side = dataset::SideBySide::kLeftIsRightHalf;
  return o;
}

SimulatedTake render_take(const std::string& take_dir, const sim::SimConfig& config, const sim::TrajectoryOptions& options,
                          const std::string& out_dir) {
  sim::TakeTrajectory take;
  std::string err;
  if (!sim::load_take_trajectory(take_dir, take, err)) throw std::runtime_error(err);
  const std::vector<double>& stamps = take.frame_stamps_s;

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_empty(out_dir, ec)) {
    throw std::runtime_error(out_dir + ": cannot create an empty folder for the simulated take (it exists and is not empty?)");
  }
  sim::TrajectorySimulator ts(config, take.track, stamps, options);
  FolderSink sink;
  sink.dir = out_dir;
  ts.run_to_end(sink);
  if (!sink.error.empty()) throw std::runtime_error(sink.error);
  if (sink.names.size() != stamps.size()) throw std::runtime_error(out_dir + ": not every frame was rendered");

  std::ofstream st(fs::path(out_dir) / "stamps.txt");
  char buf[64];
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    // %.17g: the stamps round-trip exactly, so the take's flags (non-increasing, bursts) repeat.
    std::snprintf(buf, sizeof(buf), "%.17g", stamps[i]);
    st << sink.names[i] << ' ' << buf << '\n';
  }
  if (!st) throw std::runtime_error(out_dir + "/stamps.txt: write failed");
  fs::copy_file(take.optitrack_path, fs::path(out_dir) / "position.dat", ec);
  if (ec) throw std::runtime_error(out_dir + "/position.dat: " + ec.message());
  return {out_dir, static_cast<int>(ts.counters().frames), static_cast<int>(ts.counters().frames_held),
          static_cast<int>(ts.counters().frames_repeated)};
}

void apply_sim_config_file(const std::string& path, sim::SimConfig& config) {
  YAML::Node root = config::parse_yaml(config::read_file(path), path);
  if (root.IsMap()) {
    root.remove("bridge");
    root.remove("preview");
  }
  sim::SimConfig c = config;
  config::YamlLoader loader(root, path);
  c.visit(loader);
  loader.reject_unknown();
  config::validate(c);
  config = c;
}

}  // namespace edgeflight::offline
