// edgeflow_service: EdgeFlow on the stereo frames of one vehicle.
#include "edgeflow_node/edgeflow_node.hpp"
#include "runtime/app.hpp"

#include <spdlog/spdlog.h>

int main(int argc, char** argv) {
  namespace rt = edgeflight::rt;
  CLI::App app{"edgeflow_service: optical flow, divergence and stereo height from edge histograms"};
  rt::CommonOptions common;
  rt::add_common_options(app, common);
  return rt::run_main("edgeflow_service", argc, argv, app, common, [&] {
    edgeflight::edgeflow_node::NodeConfig config;
    edgeflight::edgeflow::Config core = edgeflight::edgeflow_node::service_core_config();
    auto overrides = rt::load_overrides(common);
    edgeflight::edgeflow_node::load_config(overrides, config, core);
    rt::Node node(rt::node_options(common, "edgeflow_service"));
    edgeflight::edgeflow_node::EdgeFlowNode flow(node, config, core);
    const int rc = node.spin();
    spdlog::info("edgeflow_service: {}", flow.summary());
    return rc;
  });
}
