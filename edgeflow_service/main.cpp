// edgeflow_service: EdgeFlow on the stereo frames of one vehicle.
#include "edgeflight/edgeflow/board_file.hpp"
#include "edgeflight/edgeflow_node/edgeflow_node.hpp"
#include "edgeflight/runtime/app.hpp"

#include <spdlog/spdlog.h>

int main(int argc, char** argv) {
  using edgeflight::edgeflow_node::ServiceConfig;
  namespace runtime = edgeflight::runtime;
  CLI::App app{"edgeflow_service: optical flow, divergence and stereo height from edge histograms"};
  runtime::CommonOptions common;
  runtime::add_common_options(app, common);
  std::string board_file;
  app.add_option("--board", board_file,
                 "board calibration file (efctl calibrate stereo -o FILE), applied over the defaults and --config")
      ->check(CLI::ExistingFile);
  return runtime::run_main("edgeflow_service", argc, argv, app, common, [&] {
    ServiceConfig config;
    edgeflight::edgeflow::BoardInfo board;
    const auto apply_board = [&](ServiceConfig& c) {
      if (!board_file.empty()) board = edgeflight::edgeflow::apply_board_file(board_file, c.edgeflow);
    };
    if (runtime::configure<ServiceConfig>(common, config, apply_board)) return 0;
    if (!board_file.empty()) {
      spdlog::info("edgeflow_service: board '{}' from {} ({}): disparity offset {} px", board.name, board_file,
                   board.source, config.edgeflow.disparity_offset_px);
    }
    runtime::Node node(runtime::node_options(common, "edgeflow_service"));
    edgeflight::edgeflow_node::EdgeFlowNode flow(node, config.node, config.edgeflow);
    const int rc = node.spin();
    spdlog::info("edgeflow_service: {}", flow.summary());
    return rc;
  });
}
