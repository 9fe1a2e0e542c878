// YAML keys of `hw_bridge sim`: every key of the example config is read, values land in the
// right fields, unknown keys and bad lists are errors naming the key.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "edgeflight/hw_bridge/sim_config.hpp"

namespace hb = edgeflight::hw_bridge;
namespace runtime = edgeflight::runtime;
namespace sim = edgeflight::sim;

namespace {

void load(const std::string& yaml, sim::SimConfig& c, hb::SimBridgeConfig& b) {
  auto y = runtime::YamlOverrides::from_string(yaml, "test.yaml");
  hb::load_sim_config(y, c, b);
  y.reject_unknown();
}

std::string error_of(const std::string& yaml) {
  sim::SimConfig c;
  hb::SimBridgeConfig b;
  try {
    load(yaml, c, b);
    c.validate();
    b.validate();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

TEST(SimConfigYaml, ExampleConfigIsFullyReadAndValid) {
  const char* src = std::getenv("EF_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  auto y = runtime::YamlOverrides::from_file(std::string(src) + "/deploy/config/sim_default.yaml");
  sim::SimConfig c;
  hb::SimBridgeConfig b;
  hb::load_sim_config(y, c, b);
  EXPECT_NO_THROW(y.reject_unknown());
  EXPECT_NO_THROW(c.validate());
  EXPECT_NO_THROW(b.validate());
}

TEST(SimConfigYaml, ValuesReachTheirFields) {
  sim::SimConfig c;
  hb::SimBridgeConfig b;
  load("sim: {seed: 42, physics_rate_hz: 2000}\n"
       "vehicle: {mass_kg: 0.05, initial_position_xy_m: [1.5, -2], initial_height_m: 2.5}\n"
       "wind: {mean_W_m_s: [1, 2, 0.5], gust_time_constant_s: 3}\n"
       "imu: {rate_hz: 250}\n"
       "camera: {rate_hz: 50, width_px: 64, mount_rpy_rad: [0.1, 0.2, 0.3], p_BC_m: [0.01, 0, 0.02]}\n"
       "texture: {image_path: /tmp/x.png, image_metres_per_pixel: 0.01}\n"
       "bridge: {tick_s: 0.002, lag_warn_s: 0.05}\n",
       c, b);
  EXPECT_EQ(c.seed, 42u);
  EXPECT_EQ(c.physics_rate_hz, 2000.0);
  EXPECT_EQ(c.vehicle.mass_kg, 0.05);
  EXPECT_EQ(c.vehicle.initial_position_xy_m[0], 1.5);
  EXPECT_EQ(c.vehicle.initial_position_xy_m[1], -2.0);
  EXPECT_EQ(c.vehicle.initial_height_m, 2.5);
  EXPECT_EQ(c.wind.mean_W_m_s[2], 0.5);
  EXPECT_EQ(c.wind.gust_time_constant_s, 3.0);
  EXPECT_EQ(c.imu.rate_hz, 250.0);
  EXPECT_EQ(c.camera.rate_hz, 50.0);
  EXPECT_EQ(c.camera.width_px, 64);
  EXPECT_EQ(c.camera.mount_rpy_rad[2], 0.3);
  EXPECT_EQ(c.camera.p_BC_m[2], 0.02);
  EXPECT_EQ(c.texture.image_path, "/tmp/x.png");
  EXPECT_EQ(c.texture.image_metres_per_pixel, 0.01);
  EXPECT_EQ(b.tick_s, 0.002);
  EXPECT_EQ(b.lag_warn_s, 0.05);
  // Untouched fields keep the struct defaults.
  EXPECT_EQ(c.camera.height_px, sim::CameraConfig{}.height_px);
}

TEST(SimConfigYaml, ErrorsNameTheKey) {
  EXPECT_NE(error_of("camera: {rate_hzz: 30}\n").find("camera.rate_hzz"), std::string::npos);
  EXPECT_NE(error_of("sim: {start_time_ns: 5}\n").find("sim.start_time_ns"), std::string::npos);
  EXPECT_NE(error_of("wind: {mean_W_m_s: [1, 2]}\n").find("wind.mean_W_m_s"), std::string::npos);
  EXPECT_NE(error_of("vehicle: {mass_kg: heavy}\n").find("vehicle.mass_kg"), std::string::npos);
  EXPECT_NE(error_of("vehicle: {mass_kg: -1}\n").find("vehicle.mass_kg"), std::string::npos);
  EXPECT_NE(error_of("bridge: {tick_s: 5}\n").find("bridge.tick_s"), std::string::npos);
  EXPECT_EQ(error_of("camera: {rate_hz: 50}\n"), "");
}

}  // namespace
