// Configuration of `hw_bridge sim` (SimSourceConfig): the example config is fully read, values
// land in the right fields, errors name the full key path, print -> load -> print round trip.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "edgeflight/config/yaml.hpp"
#include "edgeflight/hw_bridge/sim_config.hpp"

namespace hb = edgeflight::hw_bridge;
namespace config = edgeflight::config;
namespace sim = edgeflight::sim;

namespace {

hb::SimSourceConfig load(const std::string& yaml) {
  hb::SimSourceConfig c;
  config::load_yaml(yaml, "test.yaml", c);
  config::validate(c);
  return c;
}

std::string error_of(const std::string& yaml) {
  try {
    load(yaml);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return {};
}

TEST(SimConfigYaml, ExampleConfigIsFullyReadAndValid) {
  const char* src = std::getenv("EF_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  hb::SimSourceConfig c;
  EXPECT_NO_THROW(config::load_yaml_file(std::string(src) + "/deploy/config/sim_default.yaml", c));
  EXPECT_NO_THROW(config::validate(c));
}

TEST(SimConfigYaml, ValuesReachTheirFields) {
  const hb::SimSourceConfig s = load(
      "sim: {seed: 42, physics_rate_hz: 2000}\n"
      "vehicle: {mass_kg: 0.05, initial_position_xy_m: [1.5, -2], initial_height_m: 2.5}\n"
      "wind: {mean_W_m_s: [1, 2, 0.5], gust_time_constant_s: 3}\n"
      "imu: {rate_hz: 250}\n"
      "camera: {rate_hz: 50, width_px: 64, mount_rpy_rad: [0.1, 0.2, 0.3], p_BC_m: [0.01, 0, -0.02]}\n"
      "texture: {image_path: /tmp/x.png, image_metres_per_pixel: 0.01}\n"
      "bridge: {tick_s: 0.002, lag_warn_s: 0.05}\n");
  const sim::SimConfig& c = s.sim;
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
  EXPECT_EQ(c.camera.p_BC_m[2], -0.02);
  EXPECT_EQ(c.texture.image_path, "/tmp/x.png");
  EXPECT_EQ(c.texture.image_metres_per_pixel, 0.01);
  EXPECT_EQ(s.bridge.tick_s, 0.002);
  EXPECT_EQ(s.bridge.lag_warn_s, 0.05);
  // Untouched fields keep the struct defaults.
  EXPECT_EQ(c.camera.height_px, sim::CameraConfig{}.height_px);
}

TEST(SimConfigYaml, ErrorsNameTheFullKeyPath) {
  EXPECT_EQ(error_of("camera: {rate_hzz: 30}\n"), "test.yaml: unknown key(s): camera.rate_hzz");
  EXPECT_EQ(error_of("sim: {start_time_ns: 5}\n"), "test.yaml: unknown key(s): sim.start_time_ns");
  EXPECT_EQ(error_of("wind: {mean_W_m_s: [1, 2]}\n"), "test.yaml: wind.mean_W_m_s: expected a list of 3 numbers, got a list of 2");
  EXPECT_EQ(error_of("vehicle: {mass_kg: heavy}\n"), "test.yaml: vehicle.mass_kg: cannot read 'heavy' as a number");
  EXPECT_EQ(error_of("vehicle: {mass_kg: -1}\n"), "vehicle.mass_kg: value -1 outside allowed range [0.001, 100]");
  EXPECT_EQ(error_of("camera: {fov_x_rad: 3}\n"),
            "camera.fov_x_rad: value 3 outside allowed range [0.017453292519943295, 2.6179938779914944]");
  EXPECT_EQ(error_of("camera: {p_BC_m: [0, 2, 0]}\n"), "camera.p_BC_m[1]: value 2 outside allowed range [-1, 1]");
  EXPECT_EQ(error_of("bridge: {tick_s: 5}\n"), "bridge.tick_s: value 5 outside allowed range [0.0001, 0.1]");
  EXPECT_EQ(error_of("imu: {rate_hz: 300}\n"), "imu.rate_hz: value 300 not allowed: a whole divisor of sim.physics_rate_hz");
  EXPECT_EQ(error_of("camera: {rate_hz: 50}\n"), "");
}

TEST(SimConfigYaml, PrintLoadPrintRoundTrip) {
  hb::SimSourceConfig c;
  c.sim.seed = 7;
  c.sim.vehicle.initial_position_xy_m = {0.25, -1.0 / 3.0};
  c.sim.camera.mount_rpy_rad = {0.0, 0.01, sim::kPi / 2.0};
  c.sim.texture.image_path = "ground \"mat\".png";
  c.bridge.lag_warn_s = 0.1;
  const std::string printed = config::to_yaml(c);
  const hb::SimSourceConfig back = load(printed);
  EXPECT_EQ(back, c);
  EXPECT_EQ(config::to_yaml(back), printed);
}

}  // namespace
