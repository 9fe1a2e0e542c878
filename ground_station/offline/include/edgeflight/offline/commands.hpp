#pragma once
// Offline EdgeFlow tools for the `efctl` multi-tool:
//   efctl flow DIR [--csv OUT] [--json] [--config YAML] [--disparity-offset PX]
//                  [--calibrate-height H|optitrack] [--calibrate-frames N] [--height H] [--stamps FILE]
//                  [--side-by-side none|left-left|left-right]
//   efctl flow --histograms PREV CUR [--half-window W] [--search D] [--json]
//   efctl eval DIR... [--csv OUT] [--plot OUT.png] [--json] [--no-lk]
//   efctl sensor-stats DIR... [--json] [--static-speed M_S] [--static-rate RAD_S] [--static-frames N]
//   efctl calibrate stereo DIR --known-height H|optitrack -o BOARD.yaml [--first-s S] [--config YAML]
//   (efctl flow / eval also take --board BOARD.yaml)
// See README.md in this folder. Errors: one line on stderr naming the problem, then
// CLI::RuntimeError(exit code) is thrown, which CLI11's app.exit() turns into that exit code
// without printing anything more.
namespace CLI {
class App;
}

namespace edgeflight::offline {

void add_commands(CLI::App& app);

// The pieces, for tools that want only one of them.
void add_flow_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_sensor_stats_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);

}  // namespace edgeflight::offline
