// YAML configuration of the controller service: every key reaches its field, bad values and
// unknown keys are errors naming the key.
#include <gtest/gtest.h>

#include "edgeflight/controller_node/controller_node.hpp"

namespace ctl = edgeflight::controller;
namespace cn = edgeflight::controller_node;
namespace runtime = edgeflight::runtime;

namespace {

TEST(ControllerConfig, OverridesReachTheFields) {
  auto y = runtime::YamlOverrides::from_string(R"(
controller:
  camera: {mount_yaw_rad: 0.0, lever_x_m: 0.02}
  estimator: {min_quality: 0.5, use_tilt_model: false}
  guidance: {kp_per_s: 1.5, max_tilt_rad: 0.2, hover_height_m: 1.5}
  modes: {flow_timeout_s: 0.3, resume_on_reference: true}
  node: {setpoint_rate_hz: 100}
)");
  ctl::ControllerConfig c;
  cn::NodeConfig n;
  cn::load_config(y, c, n);
  EXPECT_NO_THROW(y.reject_unknown());
  EXPECT_EQ(c.camera.mount_yaw_rad, 0.0);
  EXPECT_EQ(c.camera.lever_x_m, 0.02);
  EXPECT_FLOAT_EQ(c.estimator.min_quality, 0.5f);
  EXPECT_FALSE(c.estimator.use_tilt_model);
  EXPECT_EQ(c.guidance.kp_per_s, 1.5);
  EXPECT_EQ(c.guidance.hover_height_m, 1.5);
  EXPECT_EQ(c.modes.flow_timeout_s, 0.3);
  EXPECT_TRUE(c.modes.resume_on_reference);
  EXPECT_EQ(n.setpoint_rate_hz, 100.0);
  EXPECT_EQ(c.guidance.ki_per_s2, ctl::GuidanceConfig{}.ki_per_s2);  // untouched keys keep defaults
}

TEST(ControllerConfig, UnknownKeyIsRejected) {
  auto y = runtime::YamlOverrides::from_string("controller: {guidance: {kp: 1.0}}");
  ctl::ControllerConfig c;
  cn::NodeConfig n;
  cn::load_config(y, c, n);
  try {
    y.reject_unknown();
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("controller.guidance.kp"), std::string::npos) << e.what();
  }
}

TEST(ControllerConfig, GyroKeysAreGoneTheControllerIntegratesNothing) {
  // The rotation arrives integrated in the flow result (edgeflow_service's node.gyro.* keys).
  auto y = runtime::YamlOverrides::from_string("controller: {gyro: {max_wait_s: 0.05}}");
  ctl::ControllerConfig c;
  cn::NodeConfig n;
  cn::load_config(y, c, n);
  EXPECT_THROW(y.reject_unknown(), std::exception);
}

TEST(ControllerConfig, OutOfRangeValueNamesTheKey) {
  auto y = runtime::YamlOverrides::from_string("controller: {modes: {imu_timeout_s: 100}}");
  ctl::ControllerConfig c;
  cn::NodeConfig n;
  try {
    cn::load_config(y, c, n);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.modes.imu_timeout_s: value 100"), std::string::npos) << e.what();
  }
  auto y2 = runtime::YamlOverrides::from_string("controller: {node: {status_rate_hz: 0}}");
  EXPECT_THROW(cn::load_config(y2, c, n), std::invalid_argument);
  auto y3 = runtime::YamlOverrides::from_string("controller: {guidance: {kp_per_s: fast}}");
  EXPECT_THROW(cn::load_config(y3, c, n), std::exception);
}

}  // namespace
