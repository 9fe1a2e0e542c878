#pragma once
// Configuration of the pocket-drone simulator. Every field is public and has its default here
// (and only here); each struct declares its keys in visit() (unit, range, doc; see
// edgeflight/config/param.hpp). validate() throws config::ConfigError naming the key, the bad
// value and the allowed range.
//
// Frames: world W is north-east-down (z down, the ground plane is z_W = 0); body B is
// forward-right-down; camera C has x to the image right (columns), y to the image bottom (rows)
// and z along the optical axis.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "edgeflight/config/param.hpp"

namespace edgeflight::sim {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
// True when slow_hz is a whole divisor of fast_hz (sensor rates against the physics rate).
inline bool rate_divides(double fast_hz, double slow_hz) {
  const double ratio = fast_hz / slow_hz;
  return std::fabs(ratio - std::round(ratio)) < 1e-9 * ratio && std::round(ratio) >= 1.0;
}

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
  // Pure delay of the roll, pitch and yaw-rate references before the response above: the
  // Lisa/S autopilot of the paper's pocket drone runs Paparazzi's attitude loop at 512 Hz, so a
  // reference waits up to one period for the loop and one more for the motor command to go out
  // (2 / 512 Hz = 3.9 ms). Rounded to whole physics steps; 0 = none.
  double attitude_delay_s = 0.004;
  // Ground effect near the floor (Cheeseman and Bennett, ARC R&M 3021, 1955): the rotors give
  // T / (1 - (R / 4z)^2) at height z of the rotor plane (taken at the body origin), R the rotor
  // radius; R / 4z is capped at 0.5 (the model's range ends near z = R / 2). 23 mm: the 46 mm
  // propeller of the Crazyflie-class rotor the vibration model uses. 0 = no ground effect.
  double ground_effect_rotor_radius_m = 0.023;
  // With the height loop on an estimate (baro on), a height reference at or below the gear
  // height is a landing: a baro cannot find the floor by height (its error is centimetres), so
  // like the land mode of small autopilots the loop descends at this climb rate until the
  // floor stops it. 0.3 m/s continues the descent the stack's LAND ramp asks for
  // (controller land_rate_m_s).
  double land_descent_rate_m_s = 0.3;

  template <class V>
  void visit(V& v) {
    v("mass_kg", mass_kg, {.unit = "kg", .min = 0.001, .max = 100.0, .doc = "vehicle mass"});
    v("size_m", size_m, {.unit = "m", .min = 0.01, .max = 5.0, .doc = "motor-to-motor; bounds the camera lever arm"});
    v("gravity_m_s2", gravity_m_s2, {.unit = "m/s^2", .min = 0.1, .max = 100.0, .doc = "gravity"});
    v("max_thrust_to_weight", max_thrust_to_weight, {.min = 1.05, .max = 20.0, .doc = "thrust saturates at this multiple of m g"});
    v("attitude_bandwidth_hz", attitude_bandwidth_hz, {.unit = "Hz", .min = 0.1, .max = 50.0, .doc = "natural frequency of the roll/pitch response"});
    v("attitude_damping", attitude_damping, {.min = 0.05, .max = 5.0, .doc = "damping of the roll/pitch response"});
    v("yaw_rate_bandwidth_hz", yaw_rate_bandwidth_hz, {.unit = "Hz", .min = 0.1, .max = 50.0, .doc = "yaw rate first-order lag"});
    v("max_tilt_rad", max_tilt_rad, {.unit = "rad", .min = 0.0, .max = deg_to_rad(60.0), .doc = "set-points clamped to +-this per axis"});
    v("max_yaw_rate_rad_s", max_yaw_rate_rad_s, {.unit = "rad/s", .min = 0.0, .max = 20.0, .doc = "yaw rate set-point clamp"});
    v("height_bandwidth_hz", height_bandwidth_hz, {.unit = "Hz", .min = 0.01, .max = 20.0, .doc = "height controller bandwidth"});
    v("height_damping", height_damping, {.min = 0.05, .max = 5.0, .doc = "height controller damping"});
    v("drag_xy_n_s_m", drag_xy_n_s_m, {.unit = "N s/m", .min = 0.0, .max = 100.0, .doc = "horizontal linear drag"});
    v("drag_z_n_s_m", drag_z_n_s_m, {.unit = "N s/m", .min = 0.0, .max = 100.0, .doc = "vertical linear drag"});
    v("setpoint_timeout_s", setpoint_timeout_s, {.unit = "s", .min = 0.001, .max = 60.0, .doc = "older set-points are ignored: hover level"});
    v("motor_time_constant_up_s", motor_time_constant_up_s, {.unit = "s", .min = 0.0, .max = 1.0, .doc = "thrust lag while spinning up"});
    v("motor_time_constant_down_s", motor_time_constant_down_s, {.unit = "s", .min = 0.0, .max = 1.0, .doc = "thrust lag while spinning down"});
    v("landing_gear_height_m", landing_gear_height_m, {.unit = "m", .min = 0.001, .max = 1.0, .doc = "body height above the floor when standing on it"});
    v("touchdown_min_rise_m", touchdown_min_rise_m, {.unit = "m", .min = 0.0, .max = 1.0, .doc = "a contact counts as a new touchdown after rising this much"});
    v("initial_position_xy_m", initial_position_xy_m, {.unit = "m", .min = -1e4, .max = 1e4, .doc = "initial north, east"});
    v("initial_height_m", initial_height_m, {.unit = "m", .min = 0.0, .max = 1000.0, .doc = "0: on the floor, motors off; above: hovering there until the first set-point"});
    v.check("initial_height_m", initial_height_m, initial_height_m == 0.0 || initial_height_m >= landing_gear_height_m,
            "0 (on the floor) or at least $landing_gear_height_m");
    v("initial_yaw_rad", initial_yaw_rad, {.unit = "rad", .min = -kPi, .max = kPi, .doc = "initial heading"});
    v("ground_effect_rotor_radius_m", ground_effect_rotor_radius_m, {.unit = "m", .min = 0.0, .max = 1.0, .doc = "rotor radius of the ground-effect model; 0 = none"});
    v("land_descent_rate_m_s", land_descent_rate_m_s, {.unit = "m/s", .min = 0.01, .max = 5.0, .doc = "baro height loop: a reference at or below the gear height descends at this rate to the floor"});
    v("attitude_delay_s", attitude_delay_s, {.unit = "s", .min = 0.0, .max = 0.1, .doc = "pure delay of the attitude references (whole physics steps); 0 = none"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const VehicleConfig&) const = default;
};

struct WindConfig {
  std::array<double, 3> mean_W_m_s{0.0, 0.0, 0.0};  // steady wind in W (NED)
  // Gusts: per-axis Ornstein-Uhlenbeck process (first-order Gauss-Markov, Dryden-like spectrum).
  double gust_std_m_s = 0.1;             // stationary standard deviation, horizontal axes
  double gust_vertical_ratio = 0.5;      // vertical std = ratio * horizontal std
  double gust_time_constant_s = 2.0;

  template <class V>
  void visit(V& v) {
    v("mean_W_m_s", mean_W_m_s, {.unit = "m/s", .min = -50.0, .max = 50.0, .doc = "steady wind north, east, down"});
    v("gust_std_m_s", gust_std_m_s, {.unit = "m/s", .min = 0.0, .max = 20.0, .doc = "gust standard deviation, horizontal"});
    v("gust_vertical_ratio", gust_vertical_ratio, {.min = 0.0, .max = 2.0, .doc = "vertical gust std / horizontal"});
    v("gust_time_constant_s", gust_time_constant_s, {.unit = "s", .min = 0.01, .max = 1000.0, .doc = "gust correlation time"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const WindConfig&) const = default;
};

// A small MEMS IMU, the InvenSense MPU-9250 of the Lisa/S autopilot: white noise from its
// datasheet (PS-MPU-9250A-01 rev 1.1, table 1: gyro rate noise 0.01 deg/s/sqrt(Hz), table 2:
// accel noise 300 ug/sqrt(Hz)); that datasheet gives no bias stability, so the bias random walks
// are the Allan-deviation values measured on the BMI160 of the TUM VI benchmark (Schubert et
// al., IROS 2018), a MEMS part of the same class and noise floor.
struct ImuConfig {
  double rate_hz = 500.0;                // must divide the physics rate
  double gyro_noise_density_rad_s_sqrt_hz = 1.745e-4;
  double gyro_bias_random_walk_rad_s2_sqrt_hz = 2.2e-5;
  double accel_noise_density_m_s2_sqrt_hz = 2.94e-3;
  double accel_bias_random_walk_m_s3_sqrt_hz = 8.6e-4;

  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, {.unit = "Hz", .min = 1.0, .max = 10000.0, .doc = "sample rate (a whole divisor of sim.physics_rate_hz)"});
    v("gyro_noise_density_rad_s_sqrt_hz", gyro_noise_density_rad_s_sqrt_hz, {.unit = "rad/s/sqrt(Hz)", .min = 0.0, .max = 1.0, .doc = "gyro white noise"});
    v("gyro_bias_random_walk_rad_s2_sqrt_hz", gyro_bias_random_walk_rad_s2_sqrt_hz, {.unit = "rad/s^2/sqrt(Hz)", .min = 0.0, .max = 1.0, .doc = "gyro bias random walk"});
    v("accel_noise_density_m_s2_sqrt_hz", accel_noise_density_m_s2_sqrt_hz, {.unit = "m/s^2/sqrt(Hz)", .min = 0.0, .max = 10.0, .doc = "accelerometer white noise"});
    v("accel_bias_random_walk_m_s3_sqrt_hz", accel_bias_random_walk_m_s3_sqrt_hz, {.unit = "m/s^3/sqrt(Hz)", .min = 0.0, .max = 10.0, .doc = "accelerometer bias random walk"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const ImuConfig&) const = default;
};

struct CameraConfig {
  int width_px = 128;                    // per camera
  int height_px = 96;
  double fov_x_rad = deg_to_rad(57.4);
  double fov_y_rad = deg_to_rad(44.5);
  double baseline_m = 0.06;              // left camera at -baseline/2 along x_C, right at +baseline/2
  double rate_hz = 25.0;                 // must divide the physics rate
  double exposure_s = 0.004;             // centred on the stamp minus the stamp error
  int motion_blur_samples = 1;           // sub-exposure renders averaged; 1 = no motion blur
  double read_noise_std_dn = 1.1;        // Gaussian read noise [8-bit digital numbers]
  double vignetting = 0.18;              // relative gain loss at the image corners (0 = none)
  double gain = 1.0;                     // texture value -> digital number
  double sky_dn = 0.0;                   // value of rays that do not hit the ground
  // Mounting R_BC as roll, pitch, yaw (ZYX) of C in B. The default yaw of +90 deg makes image
  // +x = body right (y_B), image +y = body backward (-x_B), optical axis = body down: the
  // camera looks down with the top of the image pointing forward.
  std::array<double, 3> mount_rpy_rad{0.0, 0.0, kPi / 2.0};
  std::array<double, 3> p_BC_m{0.0, 0.0, 0.0};  // stereo-rig centre in B
  // Sensor-model effects (README "Sensor model": each default's source; 0 = off).
  double gain_jitter_rel_std = 0.0007;   // per-frame relative gain change (auto-exposure steps)
  // Blur that changes from frame to frame with the motion: per frame the image moves for a time
  // f |N(0, 1)| frame periods (f = blur_time_period_fraction, clamped to one period) about the
  // exposure instant, and each camera is box-blurred along each image axis by the image centre's
  // motion over that time. The takes' sharpness changes this much between consecutive frames,
  // and on the image axis they move along (README "Sensor model"); a constant exposure blur
  // (exposure_s) does not. In periods, like the capture jitter it comes with: the takes are all
  // logged at 7-8 Hz, so they cannot tell a time from a fraction of the period.
  double blur_time_period_fraction = 0.56;
  double flicker_amplitude_rel = 0.0;    // relative amplitude of a light flicker line
  double flicker_hz = 100.0;             // its frequency
  double distortion_k1 = 0.0;            // radial distortion x_d = x_u (1 + k1 r_u^2)
  // Added to u_left - u_right (an unrectified rig). 0 here: a process that starts the simulator
  // without a config gets a pair whose disparity needs no calibration. The board's measured
  // misalignment is in deploy/config/sim_default.yaml, and the stacks that use that file give
  // EdgeFlow the matching board calibration (deploy/config/sim_board.yaml).
  double right_disparity_offset_px = 0.0;
  // Gaussian error of the delivered stamp about the exposure instant, as a fraction of the frame
  // period: a stamp taken on arrival is asynchronous with the capture within about one period,
  // and the takes show the same fraction at 7-8 Hz (README "Sensor model").
  double stamp_jitter_period_fraction = 0.227;
  double frame_drop_rate = 0.0058;       // per frame: not delivered
  double frame_repeat_rate = 0.0059;     // per frame: previous frame's pixels again, new stamp

  template <class V>
  void visit(V& v) {
    v("width_px", width_px, {.unit = "px", .min = 8, .max = 640, .doc = "per camera (640x480: the StereoFrame bound)"});
    v("height_px", height_px, {.unit = "px", .min = 8, .max = 480, .doc = "per camera"});
    v("fov_x_rad", fov_x_rad, {.unit = "rad", .min = deg_to_rad(1.0), .max = deg_to_rad(150.0), .doc = "field of view along image x"});
    v("fov_y_rad", fov_y_rad, {.unit = "rad", .min = deg_to_rad(1.0), .max = deg_to_rad(150.0), .doc = "field of view along image y"});
    v("baseline_m", baseline_m, {.unit = "m", .min = 0.0, .max = 1.0, .doc = "stereo baseline along x_C"});
    v("rate_hz", rate_hz, {.unit = "Hz", .min = 0.1, .max = 1000.0, .doc = "frame rate (a whole divisor of sim.physics_rate_hz)"});
    v("exposure_s", exposure_s, {.unit = "s", .min = 0.0, .max = 0.1, .doc = "exposure time, centred on the frame stamp minus its stamp error"});
    v.check("exposure_s", exposure_s, exposure_s * rate_hz <= 1.0, "at most one frame period 1/$rate_hz");
    v("motion_blur_samples", motion_blur_samples, {.min = 1, .max = 16, .doc = "sub-exposure renders averaged; 1 = no motion blur"});
    v("read_noise_std_dn", read_noise_std_dn, {.unit = "DN", .min = 0.0, .max = 50.0, .doc = "Gaussian read noise"});
    v("vignetting", vignetting, {.min = 0.0, .max = 0.95, .doc = "relative gain loss at the image corners"});
    v("gain", gain, {.unit = "DN", .min = 0.01, .max = 100.0, .doc = "texture value to digital number"});
    v("sky_dn", sky_dn, {.unit = "DN", .min = 0.0, .max = 255.0, .doc = "value of rays that miss the ground"});
    v("mount_rpy_rad", mount_rpy_rad, {.unit = "rad", .min = -2.0 * kPi, .max = 2.0 * kPi, .doc = "mounting R_BC as roll, pitch, yaw (ZYX) of C in B"});
    v("p_BC_m", p_BC_m, {.unit = "m", .min = -1.0, .max = 1.0, .doc = "stereo-rig centre in B"});
    v("gain_jitter_rel_std", gain_jitter_rel_std, {.min = 0.0, .max = 0.5, .doc = "per-frame relative gain change std (auto-exposure); 0 = off"});
    v("blur_time_period_fraction", blur_time_period_fraction, {.min = 0.0, .max = 2.0, .doc = "per frame the image is box-blurred by its motion over f|N(0,1)| frame periods (at most one period); 0 = off"});
    v("flicker_amplitude_rel", flicker_amplitude_rel, {.min = 0.0, .max = 0.5, .doc = "relative amplitude of a light flicker sine; 0 = off"});
    v("flicker_hz", flicker_hz, {.unit = "Hz", .min = 0.01, .max = 1000.0, .doc = "flicker frequency"});
    v("distortion_k1", distortion_k1, {.min = -0.3, .max = 0.3, .doc = "radial distortion x_d = x_u (1 + k1 r_u^2), normalised coordinates; 0 = off"});
    v("right_disparity_offset_px", right_disparity_offset_px, {.unit = "px", .min = -20.0, .max = 20.0, .doc = "added to the disparity u_left - u_right (unrectified rig); 0 = off"});
    v("stamp_jitter_period_fraction", stamp_jitter_period_fraction, {.min = 0.0, .max = 0.45, .doc = "std of the delivered stamp's Gaussian error about the exposure instant, in frame periods (clamped to 0.45 periods); 0 = off"});
    v("frame_drop_rate", frame_drop_rate, {.min = 0.0, .max = 0.5, .doc = "probability a frame is not delivered; 0 = off"});
    v("frame_repeat_rate", frame_repeat_rate, {.min = 0.0, .max = 0.5, .doc = "probability a frame repeats the previous one's pixels; 0 = off"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const CameraConfig&) const = default;
};

struct TextureConfig {
  // Image (PGM, PNG or BMP) tiled over the ground; empty = built-in procedural play mat.
  std::string image_path;
  double image_metres_per_pixel = 0.004;
  // Procedural play mat: tiles, blobs with sharp edges and multi-octave value noise.
  std::uint64_t procedural_seed = 1;
  int procedural_size_px = 1024;         // power of two
  double procedural_metres_per_texel = 0.005;
  // Scene effects (0 = off), baked into the texture (periodic like it, texel (0, 0) at the origin):
  // discs where the mat loses its contrast, and a band of plain floor.
  double textureless_fraction = 0.14;    // ground area covered by low-contrast discs
  double textureless_patch_diameter_m = 0.6;
  double textureless_contrast = 0.1;     // contrast kept inside them (1 = unchanged)
  double plain_floor_start_m = 2.0;      // band of plain floor from this north coordinate...
  double plain_floor_width_m = 1.0;      // ...this wide (repeats with the texture's tile)
  double plain_floor_contrast = 0.1;

  template <class V>
  void visit(V& v) {
    v("image_path", image_path, {.doc = "PGM/PNG/BMP tiled over the ground; empty = procedural play mat"});
    v("image_metres_per_pixel", image_metres_per_pixel, {.unit = "m", .min = 1e-5, .max = 10.0, .doc = "ground size of one image pixel"});
    v("procedural_seed", procedural_seed, {.doc = "seed of the procedural play mat"});
    v("procedural_size_px", procedural_size_px, {.unit = "px", .min = 16, .max = 8192, .doc = "procedural texture size (a power of two)"});
    v.check("procedural_size_px", procedural_size_px, (procedural_size_px & (procedural_size_px - 1)) == 0, "a power of two");
    v("procedural_metres_per_texel", procedural_metres_per_texel, {.unit = "m", .min = 1e-5, .max = 10.0, .doc = "ground size of one procedural texel"});
    v("textureless_fraction", textureless_fraction, {.min = 0.0, .max = 0.9, .doc = "ground area fraction in low-contrast discs; 0 = off"});
    v("textureless_patch_diameter_m", textureless_patch_diameter_m, {.unit = "m", .min = 0.01, .max = 10.0, .doc = "diameter of those discs"});
    v("textureless_contrast", textureless_contrast, {.min = 0.0, .max = 1.0, .doc = "contrast kept inside them (1 = unchanged)"});
    v("plain_floor_start_m", plain_floor_start_m, {.unit = "m", .min = -1e4, .max = 1e4, .doc = "north coordinate where the plain-floor band starts"});
    v("plain_floor_width_m", plain_floor_width_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "width of the plain-floor band (repeats with the texture tile); 0 = off"});
    v("plain_floor_contrast", plain_floor_contrast, {.min = 0.0, .max = 1.0, .doc = "contrast kept on the plain floor"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const TextureConfig&) const = default;
};

// Rotor vibration: a sensor-side motion about the rigid-body state (the truth does not carry
// it), felt by the IMU and by the camera pose. Each rotor turns at the speed its share of the
// actual thrust needs, rpm = sqrt(T / rotors / thrust_coefficient); the vibration has a
// once-per-revolution part (rotor and motor imbalance; x and y in quadrature, as a rotating
// imbalance force gives) and a blade-passage part at blades x that frequency. Amplitudes are
// given at hover thrust (m g) and scale with thrust (an imbalance force grows with rpm^2, i.e.
// with thrust). The rotor frequency at hover of this 40 g vehicle is ~294 Hz, above the IMU's
// Nyquist rate: sampled at the IMU instants it aliases, as on a real MEMS part.
struct VibrationConfig {
  // Crazyflie 2.0 rotor (46 mm propeller, 7 mm coreless motor), Foerster, "System
  // Identification of the Crazyflie 2.0 Nano Quadrocopter", ETH Zurich 2015: k_T = 3.1582e-10 N/rpm^2.
  double thrust_coefficient_n_per_rpm2 = 3.1582e-10;
  int rotors = 4;
  int blades = 2;
  // Amplitudes at hover thrust as the sensor outputs them (after its own low-pass filter), body
  // axes. No IMU log of this vehicle exists; the accelerometer level is that of a hard-mounted
  // MPU-9250 under small rotors (a few m/s^2, ArduPilot "Measuring Vibration": below 30 m/s^2
  // is flyable), the gyro level that of the same imbalance on the 40 g frame's roll/pitch
  // inertia. 0 everywhere = no vibration.
  std::array<double, 3> gyro_amplitude_rad_s{0.05, 0.05, 0.02};
  std::array<double, 3> accel_amplitude_m_s2{1.5, 1.5, 3.0};
  double blade_pass_ratio = 0.5;         // blade-passage amplitude / once-per-revolution amplitude

  template <class V>
  void visit(V& v) {
    v("thrust_coefficient_n_per_rpm2", thrust_coefficient_n_per_rpm2, {.unit = "N/rpm^2", .min = 1e-14, .max = 1e-3, .doc = "rotor thrust = k rpm^2; sets the rotor frequency from the thrust"});
    v("rotors", rotors, {.min = 1, .max = 16, .doc = "rotors sharing the thrust"});
    v("blades", blades, {.min = 1, .max = 8, .doc = "blades per rotor (blade-passage harmonic)"});
    v("gyro_amplitude_rad_s", gyro_amplitude_rad_s, {.unit = "rad/s", .min = 0.0, .max = 50.0, .doc = "once-per-revolution angular-rate amplitude at hover, body x, y, z; 0 = none"});
    v("accel_amplitude_m_s2", accel_amplitude_m_s2, {.unit = "m/s^2", .min = 0.0, .max = 500.0, .doc = "once-per-revolution acceleration amplitude at hover, body x, y, z; 0 = none"});
    v("blade_pass_ratio", blade_pass_ratio, {.min = 0.0, .max = 10.0, .doc = "blade-passage amplitude relative to the once-per-revolution one"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const VibrationConfig&) const = default;
};

// Barometer and the autopilot's height estimate: the vehicle's height loop acts on this
// estimate instead of the true height. Part: MEAS MS5611-01BA03 (the Lisa/S barometer), at
// OSR 4096: RMS pressure noise 0.012 mbar, output resolution 0.01 mbar (datasheet
// DA5611-01BA03, "Pressure output characteristics"), times 8.3 m/mbar near sea level
// (1 / (rho g)). Pressure and temperature conversions of 9 ms each alternate: ~50 Hz.
// The estimate is the third-order complementary filter of small autopilots (ArduCopter's
// AP_InertialNav: gains 3/tau, 3/tau^2, 1/tau^3 on the baro residual, the last one an
// accelerometer bias; INAV_TC_Z = 5 s) fed by the IMU's accelerometer samples (noise, bias and
// vibration included) rotated with the true attitude.
struct BaroConfig {
  double rate_hz = 50.0;                 // 0 = off: the height loop uses the true height
  double noise_std_m = 0.10;
  double resolution_m = 0.083;           // 0 = no quantisation
  // The datasheet gives no drift over a minute; argued: its error band over temperature
  // (+-2.5 mbar, -20..85 C) bounds the thermal drift at ~0.2 m/K, and a board next to the
  // motors warms by ~0.5 K per minute, so at most ~0.1 m per minute. 0.005 m/sqrt(s) (0.04 m
  // std after 60 s) stays below that bound.
  double bias_random_walk_m_sqrt_s = 0.005;
  double filter_time_constant_s = 5.0;

  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, {.unit = "Hz", .min = 0.0, .max = 1000.0, .doc = "baro sample rate (a whole divisor of sim.physics_rate_hz); 0 = height loop on the true height"});
    v("noise_std_m", noise_std_m, {.unit = "m", .min = 0.0, .max = 10.0, .doc = "white noise of one baro height sample"});
    v("resolution_m", resolution_m, {.unit = "m", .min = 0.0, .max = 10.0, .doc = "quantisation step of the baro height; 0 = none"});
    v("bias_random_walk_m_sqrt_s", bias_random_walk_m_sqrt_s, {.unit = "m/sqrt(s)", .min = 0.0, .max = 10.0, .doc = "baro height bias random walk"});
    v("filter_time_constant_s", filter_time_constant_s, {.unit = "s", .min = 0.05, .max = 100.0, .doc = "time constant of the baro/accelerometer complementary filter"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const BaroConfig&) const = default;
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
  VibrationConfig vibration;
  BaroConfig baro;

  // The file layout: sim.physics_rate_hz, sim.seed, then vehicle.*, wind.*, imu.*, camera.*,
  // texture.*, vibration.*, baro.* at the top level. start_time_ns is not a key (the node sets
  // it to the wall clock).
  template <class V>
  void visit(V& v) {
    v.group("sim", [&] {
      v("physics_rate_hz", physics_rate_hz, {.unit = "Hz", .min = 500.0, .max = 100000.0, .doc = "fixed integration rate"});
      const double dt_ns = 1e9 / physics_rate_hz;
      v.check("physics_rate_hz", physics_rate_hz, std::fabs(dt_ns - std::round(dt_ns)) <= 1e-6,
              "a rate whose period is a whole number of nanoseconds");
      v("seed", seed, {.doc = "wind, IMU noise and camera noise (--seed overrides)"});
    });
    v.section("vehicle", vehicle);
    v.section("wind", wind);
    v.section("imu", imu);
    v.section("camera", camera);
    v.section("texture", texture);
    v.section("vibration", vibration);
    v.section("baro", baro);
    v.check("baro.rate_hz", baro.rate_hz, baro.rate_hz == 0.0 || rate_divides(physics_rate_hz, baro.rate_hz),
            "0 (off) or a whole divisor of $sim.physics_rate_hz");
    v.check("imu.rate_hz", imu.rate_hz, rate_divides(physics_rate_hz, imu.rate_hz), "a whole divisor of $sim.physics_rate_hz");
    v.check("camera.rate_hz", camera.rate_hz, rate_divides(physics_rate_hz, camera.rate_hz), "a whole divisor of $sim.physics_rate_hz");
    const double lever_m = std::sqrt(camera.p_BC_m[0] * camera.p_BC_m[0] + camera.p_BC_m[1] * camera.p_BC_m[1] +
                                     camera.p_BC_m[2] * camera.p_BC_m[2]);
    v.check("camera.p_BC_m", lever_m, lever_m <= vehicle.size_m, "a lever arm (norm) no longer than $vehicle.size_m");
    // Standing level on the floor the camera must be above it (a ray cast from the floor sees nothing).
    v.check("camera.p_BC_m[2]", camera.p_BC_m[2], vehicle.landing_gear_height_m - camera.p_BC_m[2] >= 0.001,
            "less than $vehicle.landing_gear_height_m - 0.001 m: standing on the floor the camera is below 1 mm");
  }
  void validate() const { config::validate(*this); }  // also the cross-field rules
  bool operator==(const SimConfig&) const = default;
};

}  // namespace edgeflight::sim
