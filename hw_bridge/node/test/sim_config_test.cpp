// Configuration of `hw_bridge sim` (SimSourceConfig): the example config is fully read, values
// land in the right fields, errors name the full key path, print -> load -> print round trip.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <functional>
#include <map>
#include <set>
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

// deploy/config/sim_default.yaml and sim_ideal.yaml: the realistic default and the ideal model.
// Every key of the configuration is classified here, as a realism effect with the value that
// turns it off or as a plain model parameter: a key added to the model and listed in neither
// fails, so a new effect cannot be left out of sim_ideal.yaml unnoticed.
class SimModelFiles : public ::testing::Test {
 protected:
  static std::string path(const char* name) {
    const char* src = std::getenv("EF_SOURCE_DIR");
    return std::string(src != nullptr ? src : ".") + "/deploy/config/" + name;
  }
  static hb::SimSourceConfig load_file(const char* name) {
    hb::SimSourceConfig c;
    config::load_yaml_file(path(name), c);
    config::validate(c);
    return c;
  }
  // Every key of `c` with its printed value ("wind.gust_std_m_s" -> "0.1", lists as "[0, 0, 0]").
  static std::map<std::string, std::string> keys_of(const hb::SimSourceConfig& c) {
    std::map<std::string, std::string> out;
    std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& n, const std::string& at) {
      if (n.IsMap()) {
        for (const auto& kv : n) walk(kv.second, (at.empty() ? "" : at + ".") + kv.first.as<std::string>());
      } else {
        YAML::Emitter e;
        e << YAML::Flow << n;
        out[at] = e.c_str();
      }
    };
    walk(YAML::Load(config::to_yaml(c)), "");
    return out;
  }
};

// A realism effect and its off value, as the printer writes it.
const std::map<std::string, std::string>& realism_effects_off() {
  static const std::map<std::string, std::string> m = {
      {"wind.mean_W_m_s", "[0.0, 0.0, 0.0]"},
      {"wind.gust_std_m_s", "0.0"},
      {"imu.gyro_noise_density_rad_s_sqrt_hz", "0.0"},
      {"imu.gyro_bias_random_walk_rad_s2_sqrt_hz", "0.0"},
      {"imu.accel_noise_density_m_s2_sqrt_hz", "0.0"},
      {"imu.accel_bias_random_walk_m_s3_sqrt_hz", "0.0"},
      {"camera.read_noise_std_dn", "0.0"},
      {"camera.vignetting", "0.0"},
      {"camera.motion_blur_samples", "1"},
      {"camera.gain_jitter_rel_std", "0.0"},
      {"camera.blur_time_period_fraction", "0.0"},
      {"camera.flicker_amplitude_rel", "0.0"},
      {"camera.distortion_k1", "0.0"},
      {"camera.right_disparity_offset_px", "0.0"},
      {"camera.stamp_jitter_period_fraction", "0.0"},
      {"camera.frame_drop_rate", "0.0"},
      {"camera.frame_repeat_rate", "0.0"},
      {"texture.textureless_fraction", "0.0"},
      {"texture.plain_floor_width_m", "0.0"},
      {"vehicle.attitude_delay_s", "0.0"},
      {"vehicle.ground_effect_rotor_radius_m", "0.0"},
      {"vibration.gyro_amplitude_rad_s", "[0.0, 0.0, 0.0]"},
      {"vibration.accel_amplitude_m_s2", "[0.0, 0.0, 0.0]"},
      {"baro.rate_hz", "0.0"},
  };
  return m;
}

// Keys that are not realism effects: geometry, rates, the vehicle's response, seeds, the node's own.
const std::set<std::string>& model_parameters() {
  static const std::set<std::string> s = {
      "sim.physics_rate_hz", "sim.seed",
      "vehicle.mass_kg", "vehicle.size_m", "vehicle.gravity_m_s2", "vehicle.max_thrust_to_weight",
      "vehicle.attitude_bandwidth_hz", "vehicle.attitude_damping", "vehicle.yaw_rate_bandwidth_hz",
      "vehicle.max_tilt_rad", "vehicle.max_yaw_rate_rad_s", "vehicle.height_bandwidth_hz", "vehicle.height_damping",
      "vehicle.drag_xy_n_s_m", "vehicle.drag_z_n_s_m", "vehicle.setpoint_timeout_s",
      "vehicle.motor_time_constant_up_s", "vehicle.motor_time_constant_down_s", "vehicle.landing_gear_height_m",
      "vehicle.touchdown_min_rise_m", "vehicle.initial_position_xy_m", "vehicle.initial_height_m",
      "vehicle.initial_yaw_rad",
      "wind.gust_vertical_ratio", "wind.gust_time_constant_s",  // shape of the gusts; their size is the effect
      "imu.rate_hz",
      "camera.width_px", "camera.height_px", "camera.fov_x_rad", "camera.fov_y_rad", "camera.baseline_m",
      "camera.rate_hz", "camera.exposure_s", "camera.gain", "camera.sky_dn", "camera.mount_rpy_rad", "camera.p_BC_m",
      "texture.image_path", "texture.image_metres_per_pixel", "texture.procedural_seed", "texture.procedural_size_px",
      "texture.procedural_metres_per_texel",
      "camera.flicker_hz",  // the flicker's frequency; its amplitude is the effect
      "texture.textureless_patch_diameter_m", "texture.textureless_contrast", "texture.plain_floor_start_m",
      "texture.plain_floor_contrast",  // shape of the scene's texture loss; its extent is the effect
      "vehicle.land_descent_rate_m_s",
      "vibration.thrust_coefficient_n_per_rpm2", "vibration.rotors", "vibration.blades", "vibration.blade_pass_ratio",
      "baro.noise_std_m", "baro.resolution_m", "baro.bias_random_walk_m_sqrt_s", "baro.filter_time_constant_s",
      "bridge.tick_s", "bridge.max_step_per_tick_s", "bridge.lag_warn_s", "preview.rate_hz", "preview.factor",
  };
  return s;
}

TEST_F(SimModelFiles, DefaultFileIsExactlyTheStructDefaultsAndTheBoardsMisalignment) {
  const auto file = keys_of(load_file("sim_default.yaml")), defaults = keys_of(hb::SimSourceConfig{});
  for (const auto& [key, value] : defaults) {
    if (key == "camera.right_disparity_offset_px") continue;  // the one the file adds (below)
    EXPECT_EQ(file.at(key), value) << key << ": sim_default.yaml must hold the config structs' defaults (the realistic model)";
  }
  EXPECT_NE(load_file("sim_default.yaml").sim.camera.right_disparity_offset_px, 0.0)
      << "the realistic model has the board's stereo misalignment";
}

// The stacks give EdgeFlow sim_board.yaml beside sim_default.yaml: its calibration must be the
// simulated board's misalignment, or every height of a demo flight is off by the same factor.
TEST_F(SimModelFiles, BoardCalibrationMatchesTheSimulatedBoard) {
  const YAML::Node board = YAML::LoadFile(path("sim_board.yaml"));
  ASSERT_TRUE(board["edgeflow"]["disparity_offset_px"]) << "sim_board.yaml: edgeflow.disparity_offset_px";
  EXPECT_DOUBLE_EQ(board["edgeflow"]["disparity_offset_px"].as<double>(),
                   load_file("sim_default.yaml").sim.camera.right_disparity_offset_px);
}

TEST_F(SimModelFiles, EveryKeyIsClassifiedAsRealismEffectOrModelParameter) {
  for (const auto& [key, value] : keys_of(hb::SimSourceConfig{})) {
    const bool effect = realism_effects_off().count(key) == 1, parameter = model_parameters().count(key) == 1;
    EXPECT_TRUE(effect != parameter) << key << ": list it in realism_effects_off() with the value that turns it off "
                                     << "(and set that value in deploy/config/sim_ideal.yaml), or in model_parameters()";
  }
  const auto keys = keys_of(hb::SimSourceConfig{});
  for (const auto& [key, off] : realism_effects_off()) EXPECT_EQ(keys.count(key), 1u) << key << " is not a key";
  for (const auto& key : model_parameters()) EXPECT_EQ(keys.count(key), 1u) << key << " is not a key";
}

TEST_F(SimModelFiles, IdealFileTurnsEveryRealismEffectOff) {
  const auto ideal = keys_of(load_file("sim_ideal.yaml"));
  const auto defaults = keys_of(hb::SimSourceConfig{});
  for (const auto& [key, off] : realism_effects_off()) {
    ASSERT_EQ(ideal.count(key), 1u) << key;
    EXPECT_EQ(ideal.at(key), off) << key << " is not off in sim_ideal.yaml";
  }
  // Everything else is the default model: the two files differ only in the effects.
  for (const auto& key : model_parameters()) EXPECT_EQ(ideal.at(key), defaults.at(key)) << key;
}
