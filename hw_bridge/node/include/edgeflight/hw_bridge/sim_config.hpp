#pragma once
// YAML keys for the simulator source (`hw_bridge sim --config FILE`).
//
// Every public field of sim::SimConfig has a key; its default stays in sim/config.hpp (only
// there). Keys are the struct path with the SimConfig top-level fields under `sim.`:
//   sim.physics_rate_hz, sim.seed
//   vehicle.<field>   (vehicle.mass_kg, vehicle.initial_position_xy_m: [x, y], ...)
//   wind.<field>      (wind.mean_W_m_s: [n, e, d], wind.gust_std_m_s, ...)
//   imu.<field>, camera.<field> (camera.mount_rpy_rad: [r, p, y], camera.p_BC_m: [x, y, z]),
//   texture.<field>   (texture.image_path, ...)
//   bridge.<field>    (the node's own pacing settings, SimBridgeConfig below)
// sim.start_time_ns is not a key: the node sets it to the wall-clock epoch at start.
// Arrays are YAML lists of exactly their length.
#include <cstdint>

#include "edgeflight/runtime/config.hpp"
#include "edgeflight/sim/config.hpp"

namespace edgeflight::hw_bridge {

// How the node paces the simulator against the wall clock.
struct SimBridgeConfig {
  double tick_s = 0.001;            // executor timer period driving step_until_ns
  double max_step_per_tick_s = 0.05;  // simulated time one tick may advance (keeps set-points flowing while catching up)
  double lag_warn_s = 0.02;         // lag behind the wall clock above which the node reports it

  void validate() const;  // runtime::ConfigError naming the key, the value and the range
};

// Reads every SimConfig key and the bridge.* keys present in `y` (does not reject unknown keys
// nor validate: the caller does both once all readers have run).
void load_sim_config(runtime::YamlOverrides& y, sim::SimConfig& sim, SimBridgeConfig& bridge);

}  // namespace edgeflight::hw_bridge
