#pragma once
// Configuration of the pocket-drone simulator. Every field is public and has its default here
// (and only here); the runtime fills these from YAML and calls validate(), which throws
// std::invalid_argument naming the key, the bad value and the allowed range.
//
// Frames: world W is north-east-down (z down, the ground plane is z_W = 0); body B is
// forward-right-down; camera C has x to the image right (columns), y to the image bottom (rows)
// and z along the optical axis.

#include <array>
#include <cstdint>
#include <string>

namespace edgeflight::sim {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }

struct VehicleConfig {
  double mass_kg = 0.040;
  double size_m = 0.10;                  // motor-to-motor; bounds the camera lever arm
  double gravity_m_s2 = 9.81;
  double max_thrust_to_weight = 2.5;     // thrust saturates at this multiple of m*g
  // Closed inner loop: roll and pitch follow their set-points as a second-order system.
  double attitude_bandwidth_hz = 10.0;   // natural frequency of that response
  double attitude_damping = 0.8;
  double yaw_rate_bandwidth_hz = 5.0;    // yaw rate follows its set-point as a first-order lag
  double max_tilt_rad = deg_to_rad(35.0);  // set-points are clamped to +-this per axis
  double max_yaw_rate_rad_s = 3.0;
  // Vertical thrust controller holding the set-point height (PD with gravity feed-forward).
  double height_bandwidth_hz = 1.5;
  double height_damping = 1.0;
  // Linear aerodynamic drag on the air-relative velocity, F = -c (v - wind).
  double drag_xy_n_s_m = 0.02;
  double drag_z_n_s_m = 0.03;
  double setpoint_timeout_s = 0.5;       // older set-points are ignored: the vehicle hovers level
  // Motors: the collective thrust follows its command as a first-order lag, faster spinning up
  // than down (no active braking). RotorS's Crazyflie 2 model (25 g, 7 mm coreless motors) uses
  // 0.0125 s up / 0.025 s down for the rotor speed; taken here for the thrust of a ~40 g vehicle.
  double motor_time_constant_up_s = 0.0125;
  double motor_time_constant_down_s = 0.025;
  // Ground contact: the floor z_W = 0 is solid and inelastic (no bounce, no sliding). Standing
  // on it, the body origin is this high (landing gear), so the camera never sits on the floor.
  double landing_gear_height_m = 0.02;
  // A contact counts as a new touchdown (and records its speed) only after the body rose this
  // far above the floor: the motors' spin-down lag lifts a vehicle that lands under power for a
  // fraction of a millimetre, which is the same landing, not a second one.
  double touchdown_min_rise_m = 0.005;
  // Initial state: level, at rest, at initial_position_xy_m and initial_yaw_rad.
  // initial_height_m = 0: standing on the floor, motors off, until an armed set-point arrives.
  // Above 0 (at least landing_gear_height_m): hovering at that height with the motors running,
  // holding it until the first set-point arrives (whose `armed` then rules).
  std::array<double, 2> initial_position_xy_m{0.0, 0.0};
  double initial_height_m = 0.0;
  double initial_yaw_rad = 0.0;

  void validate() const;
};

struct WindConfig {
  std::array<double, 3> mean_W_m_s{0.0, 0.0, 0.0};  // steady wind in W (NED)
  // Gusts: per-axis Ornstein-Uhlenbeck process (first-order Gauss-Markov, Dryden-like spectrum).
  double gust_std_m_s = 0.1;             // stationary standard deviation, horizontal axes
  double gust_vertical_ratio = 0.5;      // vertical std = ratio * horizontal std
  double gust_time_constant_s = 2.0;

  void validate() const;
};

struct ImuConfig {
  double rate_hz = 500.0;                // must divide the physics rate
  double gyro_noise_density_rad_s_sqrt_hz = 3.0e-4;
  double gyro_bias_random_walk_rad_s2_sqrt_hz = 2.0e-5;
  double accel_noise_density_m_s2_sqrt_hz = 4.0e-3;
  double accel_bias_random_walk_m_s3_sqrt_hz = 3.0e-4;

  void validate() const;
};

struct CameraConfig {
  int width_px = 128;                    // per camera
  int height_px = 96;
  double fov_x_rad = deg_to_rad(57.4);
  double fov_y_rad = deg_to_rad(44.5);
  double baseline_m = 0.06;              // left camera at -baseline/2 along x_C, right at +baseline/2
  double rate_hz = 25.0;                 // must divide the physics rate
  double exposure_s = 0.004;             // frames are stamped at mid-exposure
  int motion_blur_samples = 1;           // sub-exposure renders averaged; 1 = no motion blur
  double read_noise_std_dn = 1.0;        // Gaussian read noise [8-bit digital numbers]
  double vignetting = 0.25;              // relative gain loss at the image corners (0 = none)
  double gain = 1.0;                     // texture value -> digital number
  double sky_dn = 0.0;                   // value of rays that do not hit the ground
  // Mounting R_BC as roll, pitch, yaw (ZYX) of C in B. The default yaw of +90 deg makes image
  // +x = body right (y_B), image +y = body backward (-x_B), optical axis = body down: the
  // camera looks down with the top of the image pointing forward.
  std::array<double, 3> mount_rpy_rad{0.0, 0.0, kPi / 2.0};
  std::array<double, 3> p_BC_m{0.0, 0.0, 0.0};  // stereo-rig centre in B

  void validate() const;
};

struct TextureConfig {
  // Image (PGM, PNG or BMP) tiled over the ground; empty = built-in procedural play mat.
  std::string image_path;
  double image_metres_per_pixel = 0.004;
  // Procedural play mat: tiles, blobs with sharp edges and multi-octave value noise.
  std::uint64_t procedural_seed = 1;
  int procedural_size_px = 1024;         // power of two
  double procedural_metres_per_texel = 0.005;

  void validate() const;
};

struct SimConfig {
  double physics_rate_hz = 1000.0;       // fixed integration step; 1e9 / rate must be whole ns
  std::uint64_t seed = 1;                // wind, IMU noise and camera noise
  std::uint64_t start_time_ns = 0;       // clock value at the initial state (stamps are offset)
  VehicleConfig vehicle;
  WindConfig wind;
  ImuConfig imu;
  CameraConfig camera;
  TextureConfig texture;

  void validate() const;  // also checks the cross-field constraints (rates dividing, exposure)
};

}  // namespace edgeflight::sim
