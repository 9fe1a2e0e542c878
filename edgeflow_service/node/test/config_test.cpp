// edgeflow_service's configuration (ServiceConfig: `node:` and `edgeflow:`): full key paths in
// errors, unknown keys rejected, print -> load -> print round trip.
#include <gtest/gtest.h>

#include <string>

#include "edgeflight/config/yaml.hpp"
#include "edgeflight/edgeflow_node/edgeflow_node.hpp"

namespace en = edgeflight::edgeflow_node;
namespace config = edgeflight::config;

namespace {

std::string error_of(const std::string& text) {
  try {
    en::ServiceConfig c;
    config::load_yaml(text, "flow.yaml", c);
    config::validate(c);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(EdgeFlowServiceConfig, KeysReachTheFields) {
  en::ServiceConfig c;
  config::load_yaml("node:\n  use_gyro: false\n  camera: {mount_yaw_rad: 0.5}\n  gyro: {max_wait_s: 0.1}\n"
                    "edgeflow:\n  max_width: 128\n  gradient: sobel\n  refine_iterations: 0\n",
                    "flow.yaml", c);
  EXPECT_FALSE(c.node.use_gyro);
  EXPECT_EQ(c.node.camera.mount_yaw_rad, 0.5);
  EXPECT_EQ(c.node.gyro.max_wait_s, 0.1);
  EXPECT_EQ(c.edgeflow.max_width, 128);
  EXPECT_EQ(c.edgeflow.max_height, en::service_core_config().max_height);  // the service's default
  EXPECT_EQ(c.edgeflow.gradient, edgeflight::edgeflow::GradientKind::kSobel);
  EXPECT_EQ(c.edgeflow.refine_iterations, 0);
}

TEST(EdgeFlowServiceConfig, NestedErrorsNameTheFullKeyPath) {
  EXPECT_EQ(error_of("node:\n  camera:\n    width_px: 2\n"), "node.camera.width_px: value 2 outside allowed range [8, 4096]");
  EXPECT_EQ(error_of("node: {gyro: {max_wait_s: 1}}"), "node.gyro.max_wait_s: value 1 outside allowed range [0, 0.2]");
  EXPECT_EQ(error_of("edgeflow: {half_window: 0}"), "edgeflow.half_window: value 0 outside allowed range [1, 64]");
  EXPECT_EQ(error_of("edgeflow: {max_width: 20}"),
            "edgeflow.max_width: value 20 not allowed: at least 2 (edgeflow.half_window + edgeflow.search) + 2");
  EXPECT_EQ(error_of("edgeflow: {gradient: laplace}"), "flow.yaml: edgeflow.gradient: 'laplace' is not central_difference|sobel");
  EXPECT_EQ(error_of("node: {camera: {widthpx: 64}}\nedgeflow: {serch: 3}\n"),
            "flow.yaml: unknown key(s): edgeflow.serch, node.camera.widthpx");
}

TEST(EdgeFlowServiceConfig, PrintLoadPrintRoundTrip) {
  en::ServiceConfig c;
  c.node.use_gyro = false;
  c.node.camera.lever_y_m = 0.01;
  c.node.gyro.buffer_size = 300;
  c.edgeflow.subpixel_method = edgeflight::edgeflow::SubpixelMethod::kEquiangular;
  c.edgeflow.cross_axis_fraction = 0.07f;
  c.edgeflow.disparity_offset_px = 3.5;
  const std::string printed = config::to_yaml(c);
  en::ServiceConfig back;
  config::load_yaml(printed, "printed", back);
  EXPECT_NO_THROW(config::validate(back));
  EXPECT_EQ(back, c);
  EXPECT_EQ(config::to_yaml(back), printed);
}

}  // namespace
