#pragma once
// Camera and scene effects of the sensor model beyond the pinhole render (see README "Sensor
// model" for each default's source):
//   - FrameGain: per-frame multiplicative gain = (1 + gain_jitter) * (1 + flicker), gain_jitter
//     ~ N(0, gain_jitter_rel_std) fresh each frame (auto-exposure steps), flicker a sine of the
//     frame stamp;
//   - FrameBlur: box blur along each image axis by given lengths (the renderer sets them per
//     frame from the image motion over the frame's blur time, FrameFate::blur_time_s);
//   - LensDistortion: radial distortion x_d = x_u (1 + k1 r_u^2) (normalised pinhole
//     coordinates), applied as a precomputed bilinear remap of the rendered radiance;
//   - FrameTiming: per frame, dropped (not delivered) or repeated (the previous frame's pixels
//     again, byte for byte, with the new stamp) at given rates, and a Gaussian error of the
//     delivered stamp;
//   - apply_scene_effects: low-contrast (textureless) discs and a band of plain floor, baked into
//     the ground texture's finest level.
// All deterministic from the seed; no allocation after construction.
#include <cstdint>
#include <vector>

#include "edgeflight/sim/config.hpp"
#include "edgeflight/sim/rng.hpp"

namespace edgeflight::sim {

class FrameGain {
 public:
  FrameGain(const CameraConfig& config, std::uint64_t seed);
  // Gain factor of the frame stamped t_ns (exactly 1 with both effects off). Call once per frame.
  float next(std::uint64_t t_ns);

 private:
  double jitter_std_;
  double flicker_amplitude_;
  double flicker_hz_;
  GaussianRng rng_;
};

class FrameBlur {
 public:
  // width x height: the image the blur applies to (scratch sized here, none per frame).
  FrameBlur(int width, int height);
  // This frame's box lengths [px] along x and y (1 or less, or NaN: none along that axis;
  // longer ones, +inf too, are clamped to 2 kMaxRadius + 1).
  void set(double length_x_px, double length_y_px);
  float length_x_px() const { return length_px_[0]; }
  float length_y_px() const { return length_px_[1]; }
  // Blurs `image` (width*height floats) in place with the boxes set, edges clamped.
  void apply(float* image);

  static constexpr int kMaxRadius = 24;

 private:
  // Normalised weights of a centred box of length L >= 1 (fractional end taps); returns radius.
  static int box_weights(float length_px, float* w, int max_radius);
  void blur_lines(float* image, int count, int length, int step_line, int step_px, const float* w, int radius);

  float length_px_[2] = {1.0f, 1.0f};
  int width_, height_;
  float weights_[2][2 * kMaxRadius + 1] = {};
  int radius_[2] = {0, 0};
  std::vector<float> line_;  // one padded row or column
};

class LensDistortion {
 public:
  // fx, fy, cx, cy: the pinhole of the renderer.
  LensDistortion(const CameraConfig& config, double fx, double fy, double cx, double cy);
  bool active() const { return active_; }
  // out[pixel] = in sampled at the undistorted position of that pixel (edge-clamped bilinear).
  void apply(const float* in, float* out) const;

 private:
  struct Tap {
    std::uint32_t index;  // top-left source pixel
    float wx, wy;         // bilinear weights of the right / lower neighbour
    std::uint32_t step_x, step_y;  // 0 at the right / bottom edge (clamped)
  };
  bool active_ = false;
  std::vector<Tap> taps_;
};

struct FrameFate {
  bool dropped = false;
  bool repeated = false;
  std::int64_t stamp_error_ns = 0;
  double blur_time_s = 0.0;  // the image's motion over this time blurs it (CameraConfig::blur_time_period_fraction)
};

class FrameTiming {
 public:
  // period_s: the frame period the stamp error scales with (1 / rate_hz in the closed loop, a
  // take's median interval when its stamps are replayed).
  FrameTiming(const CameraConfig& config, std::uint64_t seed, double period_s);
  FrameFate next();

 private:
  double drop_rate_;
  double repeat_rate_;
  double jitter_std_s_;
  double max_error_s_;  // a stamp error below half a frame period keeps stamps increasing
  double blur_time_std_s_;
  double period_s_;
  Pcg32 rng_;
  GaussianRng gauss_;
  GaussianRng blur_gauss_;  // its own stream: switching the blur leaves the other draws unchanged
};

// Modifies the texture's finest level (width x height texels of mx x my metres, texel (0, 0) at
// the world origin, periodic) by the scene keys of `config`. A no-op with both effects off.
void apply_scene_effects(std::vector<float>& texels, int width, int height, double metres_per_texel_x,
                         double metres_per_texel_y, const TextureConfig& config);
bool scene_effects_active(const TextureConfig& config);

}  // namespace edgeflight::sim
