// controller_service: EdgeFlow results + IMU -> velocity estimate, attitude set-points, status.
#include <CLI/CLI.hpp>

#include "controller_node/controller_node.hpp"
#include "runtime/app.hpp"

namespace rt = edgeflight::rt;

int main(int argc, char** argv) {
  CLI::App app{"controller_service: de-rotated EdgeFlow velocity, PI guidance, flight modes and failsafes"};
  rt::CommonOptions common;
  rt::add_common_options(app, common);
  return rt::run_main("controller_service", argc, argv, app, common, [&] {
    auto overrides = rt::load_overrides(common);
    edgeflight::controller::ControllerConfig core;
    edgeflight::controller_node::NodeConfig config;
    edgeflight::controller_node::load_config(overrides, core, config);
    overrides.reject_unknown();
    rt::Node node(rt::node_options(common, "controller"));
    edgeflight::controller_node::ControllerNode controller(node, core, config);
    return node.spin();
  });
}
