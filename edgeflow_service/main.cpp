// edgeflow_service: EdgeFlow on the stereo frames of one vehicle.
#include "edgeflight/edgeflow/board_file.hpp"
#include "edgeflight/edgeflow_node/edgeflow_node.hpp"
#include "edgeflight/runtime/app.hpp"

#include <spdlog/spdlog.h>

int main(int argc, char** argv) {
  using edgeflight::edgeflow_node::ServiceConfig;
  std::string board_file;
  edgeflight::edgeflow::BoardInfo board;
  edgeflight::runtime::ServiceOptions<ServiceConfig> options;
  options.add = [&](CLI::App& app) {
    app.add_option("--board", board_file,
                   "board calibration file (efctl calibrate stereo -o FILE), applied over the defaults and --config")
        ->check(CLI::ExistingFile);
  };
  options.apply = [&](ServiceConfig& c) {
    if (!board_file.empty()) board = edgeflight::edgeflow::apply_board_file(board_file, c.edgeflow);
  };
  return edgeflight::runtime::run_service<ServiceConfig>(
      "edgeflow_service", "edgeflow_service: optical flow, divergence and stereo height from edge histograms",
      "edgeflow_service", argc, argv,
      [&](edgeflight::runtime::Node& node, const ServiceConfig& config) {
        if (!board_file.empty()) {
          spdlog::info("edgeflow_service: board '{}' from {} ({}): disparity offset {} px", board.name, board_file,
                       board.source, config.edgeflow.disparity_offset_px);
        }
        edgeflight::edgeflow_node::EdgeFlowNode flow(node, config.node, config.edgeflow);
        const int rc = node.spin();
        spdlog::info("edgeflow_service: {}", flow.summary());
        return rc;
      },
      options);
}
