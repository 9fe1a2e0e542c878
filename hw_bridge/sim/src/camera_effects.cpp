#include "edgeflight/sim/camera_effects.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::sim {

FrameGain::FrameGain(const CameraConfig& config, std::uint64_t seed)
    : jitter_std_(config.gain_jitter_rel_std),
      flicker_amplitude_(config.flicker_amplitude_rel),
      flicker_hz_(config.flicker_hz),
      rng_(seed, 0x6a17u) {}

float FrameGain::next(std::uint64_t t_ns) {
  double g = 1.0;
  if (jitter_std_ > 0.0) g *= 1.0 + jitter_std_ * rng_.next();
  if (flicker_amplitude_ > 0.0) {
    // Whole seconds and the rest apart, so a wall-clock epoch keeps its precision (seconds * f
    // is exact to ~1e-4 cycles for any epoch) and the phase never jumps.
    const auto whole_s = static_cast<double>(t_ns / 1000000000ULL);
    const auto rest_s = static_cast<double>(t_ns % 1000000000ULL) * 1e-9;
    const double phase = std::fmod(std::fmod(whole_s * flicker_hz_, 1.0) + rest_s * flicker_hz_, 1.0);
    g *= 1.0 + flicker_amplitude_ * std::sin(2.0 * kPi * phase);
  }
  return static_cast<float>(std::max(g, 0.0));
}

FrameBlur::FrameBlur(int width, int height)
    : width_(width), height_(height), line_(static_cast<std::size_t>(std::max(width, height) + 2 * kMaxRadius), 0.0f) {}

void FrameBlur::set(double length_x_px, double length_y_px) {
  const double lengths[2] = {length_x_px, length_y_px};
  for (int a = 0; a < 2; ++a) {
    const double l = std::isnan(lengths[a]) ? 1.0 : std::clamp(lengths[a], 1.0, 2.0 * kMaxRadius + 1.0);
    length_px_[a] = static_cast<float>(l);
    radius_[a] = box_weights(length_px_[a], weights_[a], kMaxRadius);
  }
}

int FrameBlur::box_weights(float length_px, float* w, int max_radius) {
  // Tap j covers [j - 1/2, j + 1/2]; the box covers [-L/2, L/2]: its weight is the overlap.
  const float half = std::min(0.5f * length_px, static_cast<float>(max_radius) + 0.5f);
  const int radius = std::min(static_cast<int>(std::ceil(half - 0.5f)), max_radius);
  float sum = 0.0f;
  for (int j = -radius; j <= radius; ++j) {
    const float lo = std::max(static_cast<float>(j) - 0.5f, -half), hi = std::min(static_cast<float>(j) + 0.5f, half);
    w[j + radius] = std::max(hi - lo, 0.0f);
    sum += w[j + radius];
  }
  for (int j = 0; j <= 2 * radius; ++j) w[j] /= sum;
  return radius;
}

void FrameBlur::blur_lines(float* image, int count, int length, int step_line, int step_px, const float* w,
                           int radius) {
  float* line = line_.data();
  for (int l = 0; l < count; ++l) {
    float* p = image + static_cast<std::ptrdiff_t>(l) * step_line;
    for (int i = 0; i < length; ++i) line[radius + i] = p[static_cast<std::ptrdiff_t>(i) * step_px];
    for (int i = 0; i < radius; ++i) {
      line[i] = line[radius];
      line[radius + length + i] = line[radius + length - 1];
    }
    for (int i = 0; i < length; ++i) {
      float acc = 0.0f;
      for (int j = 0; j <= 2 * radius; ++j) acc += w[j] * line[i + j];
      p[static_cast<std::ptrdiff_t>(i) * step_px] = acc;
    }
  }
}

void FrameBlur::apply(float* image) {
  if (radius_[0] > 0) blur_lines(image, height_, width_, width_, 1, weights_[0], radius_[0]);
  if (radius_[1] > 0) blur_lines(image, width_, height_, 1, width_, weights_[1], radius_[1]);
}

LensDistortion::LensDistortion(const CameraConfig& config, double fx, double fy, double cx, double cy) {
  const double k1 = config.distortion_k1;
  active_ = k1 != 0.0;
  if (!active_) return;
  const int w = config.width_px, h = config.height_px;
  taps_.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double xd = (u - cx) / fx, yd = (v - cy) / fy;
      // Invert x_d = x_u (1 + k1 r_u^2) by fixed-point iteration (converges for |k1| r^2 < ~0.3).
      double xu = xd, yu = yd;
      for (int it = 0; it < 8; ++it) {
        const double s = 1.0 + k1 * (xu * xu + yu * yu);
        xu = xd / s;
        yu = yd / s;
      }
      const double su = std::clamp(cx + fx * xu, 0.0, w - 1.0), sv = std::clamp(cy + fy * yu, 0.0, h - 1.0);
      const int iu = std::min(static_cast<int>(su), w - 1), iv = std::min(static_cast<int>(sv), h - 1);
      Tap& t = taps_[static_cast<std::size_t>(v * w + u)];
      t.index = static_cast<std::uint32_t>(iv * w + iu);
      t.wx = static_cast<float>(su - iu);
      t.wy = static_cast<float>(sv - iv);
      t.step_x = iu + 1 < w ? 1u : 0u;
      t.step_y = iv + 1 < h ? static_cast<std::uint32_t>(w) : 0u;
    }
  }
}

void LensDistortion::apply(const float* in, float* out) const {
  for (std::size_t i = 0; i < taps_.size(); ++i) {
    const Tap& t = taps_[i];
    const float a = in[t.index], b = in[t.index + t.step_x];
    const float c = in[t.index + t.step_y], d = in[t.index + t.step_y + t.step_x];
    const float top = a + t.wx * (b - a), bottom = c + t.wx * (d - c);
    out[i] = top + t.wy * (bottom - top);
  }
}

FrameTiming::FrameTiming(const CameraConfig& config, std::uint64_t seed, double period_s)
    : drop_rate_(config.frame_drop_rate),
      repeat_rate_(config.frame_repeat_rate),
      jitter_std_s_(config.stamp_jitter_period_fraction * period_s),
      max_error_s_(0.45 * period_s),
      blur_time_std_s_(config.blur_time_period_fraction * period_s),
      period_s_(period_s),
      rng_(seed, 0xf4a3eu),
      gauss_(seed, 0x57a3bu),
      blur_gauss_(seed, 0xb1a4u) {}

FrameFate FrameTiming::next() {
  FrameFate f;
  if (drop_rate_ > 0.0 || repeat_rate_ > 0.0) {
    const double u = rng_.uniform();
    f.dropped = u < drop_rate_;
    f.repeated = !f.dropped && u < drop_rate_ + repeat_rate_;
  }
  if (jitter_std_s_ > 0.0) {
    const double e = std::clamp(jitter_std_s_ * gauss_.next(), -max_error_s_, max_error_s_);
    f.stamp_error_ns = static_cast<std::int64_t>(std::llround(e * 1e9));
  }
  if (blur_time_std_s_ > 0.0) f.blur_time_s = std::min(blur_time_std_s_ * std::abs(blur_gauss_.next()), period_s_);
  return f;
}

bool scene_effects_active(const TextureConfig& config) {
  return (config.textureless_fraction > 0.0 && config.textureless_contrast < 1.0) ||
         (config.plain_floor_width_m > 0.0 && config.plain_floor_contrast < 1.0);
}

void apply_scene_effects(std::vector<float>& texels, int width, int height, double mx, double my,
                         const TextureConfig& config) {
  if (!scene_effects_active(config) || texels.empty()) return;
  double sum = 0.0;
  for (float t : texels) sum += t;
  // The plain floor and the patches keep the mat's mean brightness: only the contrast goes.
  const auto mean = static_cast<float>(sum / static_cast<double>(texels.size()));
  std::vector<float> keep(texels.size(), 1.0f);  // contrast kept per texel
  const double tile_x = width * mx, tile_y = height * my;

  if (config.plain_floor_width_m > 0.0 && config.plain_floor_contrast < 1.0) {
    const auto c = static_cast<float>(config.plain_floor_contrast);
    for (int x = 0; x < width; ++x) {
      double d = std::fmod((x + 0.5) * mx - config.plain_floor_start_m, tile_x);
      if (d < 0.0) d += tile_x;
      if (d >= config.plain_floor_width_m) continue;
      for (int y = 0; y < height; ++y) keep[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)] = c;
    }
  }
  if (config.textureless_fraction > 0.0 && config.textureless_contrast < 1.0) {
    const double r = 0.5 * config.textureless_patch_diameter_m;
    // Poisson-placed discs: coverage 1 - exp(-n pi r^2 / A) = fraction.
    const double per_disc = kPi * r * r / (tile_x * tile_y);
    const int discs = static_cast<int>(std::ceil(-std::log(1.0 - config.textureless_fraction) / per_disc));
    Pcg32 rng(config.procedural_seed, 0x7e11e55u);
    const auto c = static_cast<float>(config.textureless_contrast);
    for (int k = 0; k < discs; ++k) {
      const double px = rng.uniform(0.0, tile_x), py = rng.uniform(0.0, tile_y);
      const int x0 = static_cast<int>(std::floor((px - r) / mx)), x1 = static_cast<int>(std::ceil((px + r) / mx));
      const int y0 = static_cast<int>(std::floor((py - r) / my)), y1 = static_cast<int>(std::ceil((py + r) / my));
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const double dx = (x + 0.5) * mx - px, dy = (y + 0.5) * my - py;
          if (dx * dx + dy * dy > r * r) continue;
          const int wx = ((x % width) + width) % width, wy = ((y % height) + height) % height;
          float& kk = keep[static_cast<std::size_t>(wy) * static_cast<std::size_t>(width) + static_cast<std::size_t>(wx)];
          kk = std::min(kk, c);
        }
      }
    }
  }
  for (std::size_t i = 0; i < texels.size(); ++i) texels[i] = mean + keep[i] * (texels[i] - mean);
}

}  // namespace edgeflight::sim
