# The ideal simulator: `hw_bridge sim --config deploy/config/sim_ideal.yaml` (or
# `efctl launch deploy/stacks/sim.yaml --set sim_config=${deploy}/config/sim_ideal.yaml`).
#
# This file sets EVERY realism effect of the sensor and vehicle model off: no wind, no gusts, no
# IMU noise or bias drift, no rotor vibration, no barometer (the height loop sees the true
# height), no attitude-loop delay, no ground effect; no camera read noise, gain changes, flicker,
# vignetting, lens distortion, stereo misalignment, motion blur, stamp error, dropped or repeated
# frames; no textureless patches or plain floor. What is left is the noiseless geometry: the
# pinhole stereo pair over the textured floor, the attitude and height response, the motor lag,
# drag, the floor contact. Use it to tell a failure of the flight
# stack from a failure to cope with the sensors (the default, deploy/config/sim_default.yaml, is
# the realistic, measured model).
#
# Each realism key appears here with the value that turns it off (0 = off, except
# motion_blur_samples where 1 sample is no blur). hw_bridge_node_test checks that every key of the
# configuration is either a realism effect set off here or a plain model parameter, so a realism
# key added to the model without its off value here fails that test.
# Keys not named here keep the defaults of the config structs (see sim_default.yaml).
vehicle:
  attitude_delay_s: 0.0
  ground_effect_rotor_radius_m: 0.0
wind:
  mean_W_m_s: [0.0, 0.0, 0.0]
  gust_std_m_s: 0.0
imu:
  gyro_noise_density_rad_s_sqrt_hz: 0.0
  gyro_bias_random_walk_rad_s2_sqrt_hz: 0.0
  accel_noise_density_m_s2_sqrt_hz: 0.0
  accel_bias_random_walk_m_s3_sqrt_hz: 0.0
camera:
  read_noise_std_dn: 0.0
  vignetting: 0.0
  motion_blur_samples: 1
  gain_jitter_rel_std: 0.0
  blur_time_period_fraction: 0.0
  flicker_amplitude_rel: 0.0
  distortion_k1: 0.0
  right_disparity_offset_px: 0.0
  stamp_jitter_period_fraction: 0.0
  frame_drop_rate: 0.0
  frame_repeat_rate: 0.0
texture:
  textureless_fraction: 0.0
  plain_floor_width_m: 0.0
vibration:
  gyro_amplitude_rad_s: [0.0, 0.0, 0.0]
  accel_amplitude_m_s2: [0.0, 0.0, 0.0]
baro:
  rate_hz: 0.0
