#include "edgeflight/sim/config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace edgeflight::sim {
namespace {

template <typename T>
[[noreturn]] void fail(const std::string& key, T value, const std::string& allowed) {
  std::ostringstream os;
  os << key << " = " << value << " is invalid: allowed " << allowed;
  throw std::invalid_argument(os.str());
}

void require(const std::string& key, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    std::ostringstream range;
    range << "[" << lo << ", " << hi << "]";
    fail(key, value, range.str());
  }
}

void require_int(const std::string& key, int value, int lo, int hi) {
  if (value < lo || value > hi) {
    fail(key, value, "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

bool divides(double fast_hz, double slow_hz) {
  const double ratio = fast_hz / slow_hz;
  return std::fabs(ratio - std::round(ratio)) < 1e-9 * ratio && std::round(ratio) >= 1.0;
}

}  // namespace

void VehicleConfig::validate() const {
  require("vehicle.mass_kg", mass_kg, 0.001, 100.0);
  require("vehicle.size_m", size_m, 0.01, 5.0);
  require("vehicle.gravity_m_s2", gravity_m_s2, 0.1, 100.0);
  require("vehicle.max_thrust_to_weight", max_thrust_to_weight, 1.05, 20.0);
  require("vehicle.attitude_bandwidth_hz", attitude_bandwidth_hz, 0.1, 50.0);
  require("vehicle.attitude_damping", attitude_damping, 0.05, 5.0);
  require("vehicle.yaw_rate_bandwidth_hz", yaw_rate_bandwidth_hz, 0.1, 50.0);
  require("vehicle.max_tilt_rad", max_tilt_rad, 0.0, deg_to_rad(60.0));
  require("vehicle.max_yaw_rate_rad_s", max_yaw_rate_rad_s, 0.0, 20.0);
  require("vehicle.height_bandwidth_hz", height_bandwidth_hz, 0.01, 20.0);
  require("vehicle.height_damping", height_damping, 0.05, 5.0);
  require("vehicle.drag_xy_n_s_m", drag_xy_n_s_m, 0.0, 100.0);
  require("vehicle.drag_z_n_s_m", drag_z_n_s_m, 0.0, 100.0);
  require("vehicle.setpoint_timeout_s", setpoint_timeout_s, 0.001, 60.0);
  require("vehicle.motor_time_constant_up_s", motor_time_constant_up_s, 0.0, 1.0);
  require("vehicle.motor_time_constant_down_s", motor_time_constant_down_s, 0.0, 1.0);
  require("vehicle.landing_gear_height_m", landing_gear_height_m, 0.001, 1.0);
  require("vehicle.touchdown_min_rise_m", touchdown_min_rise_m, 0.0, 1.0);
  require("vehicle.initial_position_xy_m[0]", initial_position_xy_m[0], -1e4, 1e4);
  require("vehicle.initial_position_xy_m[1]", initial_position_xy_m[1], -1e4, 1e4);
  require("vehicle.initial_height_m", initial_height_m, 0.0, 1000.0);
  if (initial_height_m > 0.0 && initial_height_m < landing_gear_height_m) {
    fail("vehicle.initial_height_m", initial_height_m,
         "0 (on the floor) or at least vehicle.landing_gear_height_m (" + std::to_string(landing_gear_height_m) + " m)");
  }
  require("vehicle.initial_yaw_rad", initial_yaw_rad, -kPi, kPi);
}

void WindConfig::validate() const {
  for (int i = 0; i < 3; ++i) {
    require("wind.mean_W_m_s[" + std::to_string(i) + "]", mean_W_m_s[static_cast<std::size_t>(i)], -50.0, 50.0);
  }
  require("wind.gust_std_m_s", gust_std_m_s, 0.0, 20.0);
  require("wind.gust_vertical_ratio", gust_vertical_ratio, 0.0, 2.0);
  require("wind.gust_time_constant_s", gust_time_constant_s, 0.01, 1000.0);
}

void ImuConfig::validate() const {
  require("imu.rate_hz", rate_hz, 1.0, 10000.0);
  require("imu.gyro_noise_density_rad_s_sqrt_hz", gyro_noise_density_rad_s_sqrt_hz, 0.0, 1.0);
  require("imu.gyro_bias_random_walk_rad_s2_sqrt_hz", gyro_bias_random_walk_rad_s2_sqrt_hz, 0.0, 1.0);
  require("imu.accel_noise_density_m_s2_sqrt_hz", accel_noise_density_m_s2_sqrt_hz, 0.0, 10.0);
  require("imu.accel_bias_random_walk_m_s3_sqrt_hz", accel_bias_random_walk_m_s3_sqrt_hz, 0.0, 10.0);
}

void CameraConfig::validate() const {
  require_int("camera.width_px", width_px, 8, 640);  // 640x480: the StereoFrame bound
  require_int("camera.height_px", height_px, 8, 480);
  require("camera.fov_x_rad", fov_x_rad, deg_to_rad(1.0), deg_to_rad(150.0));
  require("camera.fov_y_rad", fov_y_rad, deg_to_rad(1.0), deg_to_rad(150.0));
  require("camera.baseline_m", baseline_m, 0.0, 1.0);
  require("camera.rate_hz", rate_hz, 0.1, 1000.0);
  require("camera.exposure_s", exposure_s, 0.0, 0.1);
  if (exposure_s * rate_hz > 1.0) {
    fail("camera.exposure_s", exposure_s, "at most one frame period 1/camera.rate_hz");
  }
  require_int("camera.motion_blur_samples", motion_blur_samples, 1, 16);
  require("camera.read_noise_std_dn", read_noise_std_dn, 0.0, 50.0);
  require("camera.vignetting", vignetting, 0.0, 0.95);
  require("camera.gain", gain, 0.01, 100.0);
  require("camera.sky_dn", sky_dn, 0.0, 255.0);
  for (int i = 0; i < 3; ++i) {
    require("camera.mount_rpy_rad[" + std::to_string(i) + "]", mount_rpy_rad[static_cast<std::size_t>(i)], -2.0 * kPi, 2.0 * kPi);
    require("camera.p_BC_m[" + std::to_string(i) + "]", p_BC_m[static_cast<std::size_t>(i)], -1.0, 1.0);
  }
}

void TextureConfig::validate() const {
  require("texture.image_metres_per_pixel", image_metres_per_pixel, 1e-5, 10.0);
  const int n = procedural_size_px;
  if (n < 16 || n > 8192 || (n & (n - 1)) != 0) {
    fail("texture.procedural_size_px", n, "a power of two in [16, 8192]");
  }
  require("texture.procedural_metres_per_texel", procedural_metres_per_texel, 1e-5, 10.0);
}

void SimConfig::validate() const {
  require("physics_rate_hz", physics_rate_hz, 500.0, 100000.0);
  const double dt_ns = 1e9 / physics_rate_hz;
  if (std::fabs(dt_ns - std::round(dt_ns)) > 1e-6) {
    fail("physics_rate_hz", physics_rate_hz, "a rate whose period is a whole number of nanoseconds");
  }
  vehicle.validate();
  wind.validate();
  imu.validate();
  camera.validate();
  texture.validate();
  if (!divides(physics_rate_hz, imu.rate_hz)) {
    fail("imu.rate_hz", imu.rate_hz, "a whole divisor of physics_rate_hz (" + std::to_string(physics_rate_hz) + ")");
  }
  if (!divides(physics_rate_hz, camera.rate_hz)) {
    fail("camera.rate_hz", camera.rate_hz, "a whole divisor of physics_rate_hz (" + std::to_string(physics_rate_hz) + ")");
  }
  const double lever_m = std::sqrt(camera.p_BC_m[0] * camera.p_BC_m[0] + camera.p_BC_m[1] * camera.p_BC_m[1] +
                                   camera.p_BC_m[2] * camera.p_BC_m[2]);
  // Standing level on the floor the camera must be above it (a ray cast from the floor sees nothing).
  if (vehicle.landing_gear_height_m - camera.p_BC_m[2] < 0.001) {
    fail("camera.p_BC_m[2]", camera.p_BC_m[2],
         "less than vehicle.landing_gear_height_m - 0.001 m: standing on the floor the camera is below 1 mm");
  }
  if (lever_m > vehicle.size_m) {
    fail("camera.p_BC_m", lever_m, "a lever arm no longer than vehicle.size_m (" + std::to_string(vehicle.size_m) + " m)");
  }
}

}  // namespace edgeflight::sim
