// edgeflow_service: EdgeFlow on the stereo frames of one vehicle.
#include "edgeflight/edgeflow_node/edgeflow_node.hpp"
#include "edgeflight/runtime/app.hpp"

#include <spdlog/spdlog.h>

int main(int argc, char** argv) {
  namespace runtime = edgeflight::runtime;
  CLI::App app{"edgeflow_service: optical flow, divergence and stereo height from edge histograms"};
  runtime::CommonOptions common;
  runtime::add_common_options(app, common);
  return runtime::run_main("edgeflow_service", argc, argv, app, common, [&] {
    edgeflight::edgeflow_node::ServiceConfig config;
    if (runtime::configure(common, config)) return 0;
    runtime::Node node(runtime::node_options(common, "edgeflow_service"));
    edgeflight::edgeflow_node::EdgeFlowNode flow(node, config.node, config.edgeflow);
    const int rc = node.spin();
    spdlog::info("edgeflow_service: {}", flow.summary());
    return rc;
  });
}
