// edgeflow_service: EdgeFlow on the stereo frames of one vehicle.
#include "edgeflight/edgeflow_node/edgeflow_node.hpp"
#include "edgeflight/runtime/app.hpp"

#include <spdlog/spdlog.h>

int main(int argc, char** argv) {
  using edgeflight::edgeflow_node::ServiceConfig;
  return edgeflight::runtime::run_service<ServiceConfig>(
      "edgeflow_service", "edgeflow_service: optical flow, divergence and stereo height from edge histograms",
      "edgeflow_service", argc, argv, [](edgeflight::runtime::Node& node, const ServiceConfig& config) {
        edgeflight::edgeflow_node::EdgeFlowNode flow(node, config.node, config.edgeflow);
        const int rc = node.spin();
        spdlog::info("edgeflow_service: {}", flow.summary());
        return rc;
      });
}
