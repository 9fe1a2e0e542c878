#include "edgeflight/hw_bridge/sim_config.hpp"

#include <array>
#include <string>
#include <vector>

namespace edgeflight::hw_bridge {
namespace {

template <std::size_t N>
void get_array(runtime::YamlOverrides& y, const std::string& key, std::array<double, N>& out) {
  std::vector<double> v(out.begin(), out.end());
  y.get(key, v);
  if (v.size() != N) {
    throw runtime::ConfigError(y.origin() + ": " + key + ": expected a list of " + std::to_string(N) + " numbers, got " +
                          std::to_string(v.size()));
  }
  for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
}

}  // namespace

void SimBridgeConfig::validate() const {
  runtime::require_range("bridge.tick_s", tick_s, 1e-4, 0.1);
  runtime::require_range("bridge.max_step_per_tick_s", max_step_per_tick_s, tick_s, 1.0);
  runtime::require_range("bridge.lag_warn_s", lag_warn_s, 1e-3, 10.0);
}

void load_sim_config(runtime::YamlOverrides& y, sim::SimConfig& c, SimBridgeConfig& b) {
  y.get("sim.physics_rate_hz", c.physics_rate_hz);
  y.get("sim.seed", c.seed);

  auto& v = c.vehicle;
  y.get("vehicle.mass_kg", v.mass_kg);
  y.get("vehicle.size_m", v.size_m);
  y.get("vehicle.gravity_m_s2", v.gravity_m_s2);
  y.get("vehicle.max_thrust_to_weight", v.max_thrust_to_weight);
  y.get("vehicle.attitude_bandwidth_hz", v.attitude_bandwidth_hz);
  y.get("vehicle.attitude_damping", v.attitude_damping);
  y.get("vehicle.yaw_rate_bandwidth_hz", v.yaw_rate_bandwidth_hz);
  y.get("vehicle.max_tilt_rad", v.max_tilt_rad);
  y.get("vehicle.max_yaw_rate_rad_s", v.max_yaw_rate_rad_s);
  y.get("vehicle.height_bandwidth_hz", v.height_bandwidth_hz);
  y.get("vehicle.height_damping", v.height_damping);
  y.get("vehicle.drag_xy_n_s_m", v.drag_xy_n_s_m);
  y.get("vehicle.drag_z_n_s_m", v.drag_z_n_s_m);
  y.get("vehicle.setpoint_timeout_s", v.setpoint_timeout_s);
  y.get("vehicle.motor_time_constant_up_s", v.motor_time_constant_up_s);
  y.get("vehicle.motor_time_constant_down_s", v.motor_time_constant_down_s);
  y.get("vehicle.landing_gear_height_m", v.landing_gear_height_m);
  y.get("vehicle.touchdown_min_rise_m", v.touchdown_min_rise_m);
  get_array(y, "vehicle.initial_position_xy_m", v.initial_position_xy_m);
  y.get("vehicle.initial_height_m", v.initial_height_m);
  y.get("vehicle.initial_yaw_rad", v.initial_yaw_rad);

  auto& w = c.wind;
  get_array(y, "wind.mean_W_m_s", w.mean_W_m_s);
  y.get("wind.gust_std_m_s", w.gust_std_m_s);
  y.get("wind.gust_vertical_ratio", w.gust_vertical_ratio);
  y.get("wind.gust_time_constant_s", w.gust_time_constant_s);

  auto& i = c.imu;
  y.get("imu.rate_hz", i.rate_hz);
  y.get("imu.gyro_noise_density_rad_s_sqrt_hz", i.gyro_noise_density_rad_s_sqrt_hz);
  y.get("imu.gyro_bias_random_walk_rad_s2_sqrt_hz", i.gyro_bias_random_walk_rad_s2_sqrt_hz);
  y.get("imu.accel_noise_density_m_s2_sqrt_hz", i.accel_noise_density_m_s2_sqrt_hz);
  y.get("imu.accel_bias_random_walk_m_s3_sqrt_hz", i.accel_bias_random_walk_m_s3_sqrt_hz);

  auto& cam = c.camera;
  y.get("camera.width_px", cam.width_px);
  y.get("camera.height_px", cam.height_px);
  y.get("camera.fov_x_rad", cam.fov_x_rad);
  y.get("camera.fov_y_rad", cam.fov_y_rad);
  y.get("camera.baseline_m", cam.baseline_m);
  y.get("camera.rate_hz", cam.rate_hz);
  y.get("camera.exposure_s", cam.exposure_s);
  y.get("camera.motion_blur_samples", cam.motion_blur_samples);
  y.get("camera.read_noise_std_dn", cam.read_noise_std_dn);
  y.get("camera.vignetting", cam.vignetting);
  y.get("camera.gain", cam.gain);
  y.get("camera.sky_dn", cam.sky_dn);
  get_array(y, "camera.mount_rpy_rad", cam.mount_rpy_rad);
  get_array(y, "camera.p_BC_m", cam.p_BC_m);

  auto& t = c.texture;
  y.get("texture.image_path", t.image_path);
  y.get("texture.image_metres_per_pixel", t.image_metres_per_pixel);
  y.get("texture.procedural_seed", t.procedural_seed);
  y.get("texture.procedural_size_px", t.procedural_size_px);
  y.get("texture.procedural_metres_per_texel", t.procedural_metres_per_texel);

  y.get("bridge.tick_s", b.tick_s);
  y.get("bridge.max_step_per_tick_s", b.max_step_per_tick_s);
  y.get("bridge.lag_warn_s", b.lag_warn_s);
}

}  // namespace edgeflight::hw_bridge
