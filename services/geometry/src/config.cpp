#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/geometry/gyro_integrator.hpp"

namespace edgeflight::geometry {
namespace {

template <typename T>
void require(const char* key, T value, T lo, T hi) {
  bool ok = value >= lo && value <= hi;
  if constexpr (std::is_floating_point_v<T>) ok = ok && std::isfinite(value);
  if (!ok) {
    std::ostringstream os;
    os << key << ": value " << value << " outside allowed range [" << lo << ", " << hi << "]";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

void CameraConfig::validate() const {
  require("camera.width_px", width_px, 8, 4096);
  require("camera.height_px", height_px, 8, 4096);
  require("camera.fov_x_rad", fov_x_rad, 0.01, 3.0);
  require("camera.fov_y_rad", fov_y_rad, 0.01, 3.0);
  require("camera.mount_roll_rad", mount_roll_rad, -kPi, kPi);
  require("camera.mount_pitch_rad", mount_pitch_rad, -kPi, kPi);
  require("camera.mount_yaw_rad", mount_yaw_rad, -kPi, kPi);
  require("camera.lever_x_m", lever_x_m, -1.0, 1.0);
  require("camera.lever_y_m", lever_y_m, -1.0, 1.0);
  require("camera.lever_z_m", lever_z_m, -1.0, 1.0);
}

void GyroConfig::validate() const {
  require("gyro.buffer_size", buffer_size, 2, 100000);
  require("gyro.max_gap_s", max_gap_s, 1e-4, 1.0);
  require("gyro.max_wait_s", max_wait_s, 0.0, 0.2);
  require("gyro.max_extrapolation_s", max_extrapolation_s, 0.0, 0.1);
}

double velocity_from_flow(double flow_px, double height_m, double fov_rad, int width_px, double dt_s) {
  if (!std::isfinite(flow_px) || !std::isfinite(height_m) || !std::isfinite(fov_rad) || !std::isfinite(dt_s) ||
      width_px <= 0 || !(dt_s > 0.0)) {
    return 0.0;
  }
  return -height_m * std::tan(flow_px * fov_rad / width_px) / dt_s;
}

}  // namespace edgeflight::geometry
