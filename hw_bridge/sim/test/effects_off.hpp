#pragma once
// Switches the sensor-model effects off for tests that check the clean geometry or timing
// exactly (the defaults are the realistic, measured model).
#include "edgeflight/sim/config.hpp"

namespace edgeflight::sim::test {

inline void camera_effects_off(CameraConfig& c) {
  c.gain_jitter_rel_std = 0.0;
  c.blur_time_period_fraction = 0.0;
  c.flicker_amplitude_rel = 0.0;
  c.distortion_k1 = 0.0;
  c.right_disparity_offset_px = 0.0;
  c.stamp_jitter_period_fraction = 0.0;
  c.frame_drop_rate = 0.0;
  c.frame_repeat_rate = 0.0;
}

inline void scene_effects_off(TextureConfig& t) {
  t.textureless_fraction = 0.0;
  t.plain_floor_width_m = 0.0;
}

// The clean camera: no read noise, no vignetting, no effects (pinhole geometry only).
inline CameraConfig clean_camera() {
  CameraConfig c;
  c.read_noise_std_dn = 0.0;
  c.vignetting = 0.0;
  camera_effects_off(c);
  return c;
}

inline void sensor_effects_off(SimConfig& c) {
  camera_effects_off(c.camera);
  scene_effects_off(c.texture);
}

}  // namespace edgeflight::sim::test
