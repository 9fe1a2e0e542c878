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
    auto overrides = runtime::load_overrides(common);
    edgeflight::controller::ControllerConfig core;
    edgeflight::controller_node::NodeConfig config;
    edgeflight::controller_node::load_config(overrides, core, config);
    overrides.reject_unknown();
    runtime::Node node(runtime::node_options(common, "controller"));
    edgeflight::controller_node::ControllerNode controller(node, core, config);
    return node.spin();
  });
}
