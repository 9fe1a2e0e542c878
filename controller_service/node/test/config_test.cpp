// controller_service's configuration (ServiceConfig, keys under `controller:`): every key reaches
// its field, bad values name their full key path, unknown keys are errors, and the printed
// configuration loads back to the same structs.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "edgeflight/config/yaml.hpp"
#include "edgeflight/controller_node/controller_node.hpp"

namespace ctl = edgeflight::controller;
namespace cn = edgeflight::controller_node;
namespace config = edgeflight::config;

namespace {

cn::ServiceConfig load(const std::string& text) {
  cn::ServiceConfig c;
  config::load_yaml(text, "test.yaml", c);
  config::validate(c);
  return c;
}

std::string error_of(const std::string& text) {
  try {
    load(text);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(ControllerConfig, OverridesReachTheFields) {
  const cn::ServiceConfig s = load(R"(
controller:
  camera: {mount_yaw_rad: 0.0, lever_x_m: 0.02}
  estimator: {min_quality: 0.5, use_tilt_model: false}
  guidance: {kp_per_s: 1.5, max_tilt_rad: 0.2, hover_height_m: 1.5}
  modes: {flow_timeout_s: 0.3, resume_on_reference: true}
  node: {setpoint_rate_hz: 100}
)");
  const auto& c = s.core;
  EXPECT_EQ(c.camera.mount_yaw_rad, 0.0);
  EXPECT_EQ(c.camera.lever_x_m, 0.02);
  EXPECT_FLOAT_EQ(c.estimator.min_quality, 0.5f);
  EXPECT_FALSE(c.estimator.use_tilt_model);
  EXPECT_EQ(c.guidance.kp_per_s, 1.5);
  EXPECT_EQ(c.guidance.hover_height_m, 1.5);
  EXPECT_EQ(c.modes.flow_timeout_s, 0.3);
  EXPECT_TRUE(c.modes.resume_on_reference);
  EXPECT_EQ(s.node.setpoint_rate_hz, 100.0);
  EXPECT_EQ(c.guidance.ki_per_s2, ctl::GuidanceConfig{}.ki_per_s2);  // untouched keys keep defaults
}

TEST(ControllerConfig, UnknownKeyIsRejectedByItsPath) {
  EXPECT_EQ(error_of("controller: {guidance: {kp: 1.0}}"), "test.yaml: unknown key(s): controller.guidance.kp");
  EXPECT_EQ(error_of("guidance: {kp_per_s: 1.0}"), "test.yaml: unknown key(s): guidance");
}

TEST(ControllerConfig, GyroKeysAreGoneTheControllerIntegratesNothing) {
  // The rotation arrives integrated in the flow result (edgeflow_service's node.gyro.* keys).
  EXPECT_EQ(error_of("controller: {gyro: {max_wait_s: 0.05}}"), "test.yaml: unknown key(s): controller.gyro");
}

TEST(ControllerConfig, BadValueNamesTheFullKeyPath) {
  EXPECT_EQ(error_of("controller: {modes: {flow_timeout_s: 100}}"),
            "controller.modes.flow_timeout_s: value 100 outside allowed range [0.01, 10]");
  EXPECT_EQ(error_of("controller: {node: {status_rate_hz: 0}}"),
            "controller.node.status_rate_hz: value 0 outside allowed range [0.1, 100]");
  EXPECT_EQ(error_of("controller: {camera: {width_px: 2}}"),
            "controller.camera.width_px: value 2 outside allowed range [8, 4096]");
  EXPECT_EQ(error_of("controller: {guidance: {kp_per_s: fast}}"),
            "test.yaml: controller.guidance.kp_per_s: cannot read 'fast' as a number");
  // Cross-field rules name both keys by their full path.
  EXPECT_EQ(error_of("controller: {guidance: {hover_height_m: 5}}"),
            "controller.guidance.hover_height_m: value 5 not allowed: within [controller.guidance.min_height_ref_m, "
            "controller.guidance.max_height_ref_m]");
}

TEST(ControllerConfig, PrintLoadPrintRoundTrip) {
  cn::ServiceConfig c;
  c.core.camera.mount_yaw_rad = -0.1;
  c.core.estimator.min_quality = 0.3f;
  c.core.estimator.estimate_vertical = false;
  c.core.guidance.max_tilt_rad = 0.3;
  c.core.modes.land_settle_s = 2.5;
  c.node.status_rate_hz = 5.0;
  const std::string printed = config::to_yaml(c);
  const cn::ServiceConfig back = load(printed);
  EXPECT_EQ(back, c);
  EXPECT_EQ(config::to_yaml(back), printed);
}

}  // namespace
