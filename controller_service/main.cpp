// controller_service: EdgeFlow results + IMU -> velocity estimate, attitude set-points, status.
#include <CLI/CLI.hpp>

#include "edgeflight/controller_node/controller_node.hpp"
#include "edgeflight/runtime/app.hpp"

namespace runtime = edgeflight::runtime;

int main(int argc, char** argv) {
  CLI::App app{"controller_service: de-rotated EdgeFlow velocity, PI guidance, flight modes and failsafes"};
  runtime::CommonOptions common;
  runtime::add_common_options(app, common);
  return runtime::run_main("controller_service", argc, argv, app, common, [&] {
    edgeflight::controller_node::ServiceConfig config;
    if (runtime::configure(common, config)) return 0;
    runtime::Node node(runtime::node_options(common, "controller"));
    edgeflight::controller_node::ControllerNode controller(node, config.core, config.node);
    return node.spin();
  });
}
