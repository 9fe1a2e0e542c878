// controller_service: EdgeFlow results + IMU -> velocity estimate, attitude set-points, status.
#include "edgeflight/controller_node/controller_node.hpp"
#include "edgeflight/runtime/app.hpp"

int main(int argc, char** argv) {
  using edgeflight::controller_node::ServiceConfig;
  return edgeflight::runtime::run_service<ServiceConfig>(
      "controller_service", "controller_service: de-rotated EdgeFlow velocity, PI guidance, flight modes and failsafes",
      "controller", argc, argv, [](edgeflight::runtime::Node& node, const ServiceConfig& config) {
        edgeflight::controller_node::ControllerNode controller(node, config.core, config.node);
        return node.spin();
      });
}
