#pragma once
// Ground texture tiled periodically over the plane z_W = 0, with a mip pyramid built once at
// load so that rendering at altitude is filtered (trilinear) instead of aliased.
//
// Texture coordinates: s = x_W / metres_per_texel_x, t = y_W / metres_per_texel_y, in level-0
// texels; texel (i, j) (column i, row j) has its centre at s = i + 0.5, t = j + 0.5. Sizes are
// powers of two so that tiling is a bit mask; other image sizes are resampled once at load
// (bilinear, periodic) keeping the physical size of the tile.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/sim/config.hpp"

namespace edgeflight::sim {

class Texture {
 public:
  struct Level {
    int width = 0;
    int height = 0;
    int log2_width = 0;
    int log2_height = 0;
    float scale_s = 1.0f;       // level texels per level-0 texel, per axis
    float scale_t = 1.0f;
    int shift_s = 0;            // log2(1 / scale_s), for fixed-point coordinates
    int shift_t = 0;
    std::vector<float> texels;  // row-major, values in digital numbers (0..255)
  };

  // `pixels` row-major with `stride` bytes per row; throws std::invalid_argument on bad
  // dimensions or scale (configuration time only).
  static Texture from_gray(const std::uint8_t* pixels, int width, int height, int stride,
                           double metres_per_pixel);
  // Built-in deterministic "play mat" (see TextureConfig).
  static Texture play_mat(std::uint64_t seed, int size_px, double metres_per_texel);
  // Whatever `config` asks for: the image file (read via ef_dataset) or the play mat.
  // Throws std::invalid_argument naming texture.image_path when the file cannot be read.
  static Texture from_config(const TextureConfig& config);

  int levels() const { return static_cast<int>(levels_.size()); }
  const Level& level(int i) const { return levels_[static_cast<std::size_t>(i)]; }
  double metres_per_texel_x() const { return metres_per_texel_x_; }
  double metres_per_texel_y() const { return metres_per_texel_y_; }
  double tile_size_x_m() const { return metres_per_texel_x_ * levels_[0].width; }
  double tile_size_y_m() const { return metres_per_texel_y_ * levels_[0].height; }

  // Trilinear lookup (periodic); s, t in level-0 texels (|s|, |t| < 4e6), lod = log2 of the
  // footprint in level-0 texels (clamped to the pyramid).
  float sample_trilinear(float s, float t, float lod) const;
  // The same from fixed-point level-0 coordinates with kFixedBits fractional bits (the
  // renderer's fast path: no float floor, one shift per level), and one level's bilinear lookup.
  static constexpr int kFixedBits = 8;
  float sample_trilinear_fixed(int s_fixed, int t_fixed, float lod) const;
  float sample_bilinear_fixed(int level, int s_fixed, int t_fixed) const;

 private:
  Texture() = default;
  void build_pyramid();

  std::vector<Level> levels_;
  double metres_per_texel_x_ = 0.0;
  double metres_per_texel_y_ = 0.0;
};

// Inline because the renderer calls them once or twice per pixel.
inline float Texture::sample_bilinear_fixed(int level_index, int s_fixed, int t_fixed) const {
  constexpr int one = 1 << kFixedBits;
  constexpr float inv_one = 1.0f / static_cast<float>(one);
  const Level& l = levels_[static_cast<std::size_t>(level_index)];
  // Level coordinates minus the half-texel to the first centre; >> on negatives floors (C++20).
  const int sc = (s_fixed >> l.shift_s) - one / 2;
  const int tc = (t_fixed >> l.shift_t) - one / 2;
  const float fs = static_cast<float>(sc & (one - 1)) * inv_one;
  const float ft = static_cast<float>(tc & (one - 1)) * inv_one;
  const int i0 = sc >> kFixedBits;
  const int j0 = tc >> kFixedBits;
  const int mask_s = l.width - 1;
  const int mask_t = l.height - 1;
  const int ia = i0 & mask_s;
  const int ib = (i0 + 1) & mask_s;
  const float* row_a = l.texels.data() + static_cast<std::ptrdiff_t>((j0 & mask_t) << l.log2_width);
  const float* row_b = l.texels.data() + static_cast<std::ptrdiff_t>(((j0 + 1) & mask_t) << l.log2_width);
  const float top = row_a[ia] + fs * (row_a[ib] - row_a[ia]);
  const float bottom = row_b[ia] + fs * (row_b[ib] - row_b[ia]);
  return top + ft * (bottom - top);
}

inline float Texture::sample_trilinear_fixed(int s_fixed, int t_fixed, float lod) const {
  const int top_level = static_cast<int>(levels_.size()) - 1;
  if (!(lod > 0.0f)) {
    return sample_bilinear_fixed(0, s_fixed, t_fixed);
  }
  const int l0 = static_cast<int>(lod);
  if (l0 >= top_level) {
    return sample_bilinear_fixed(top_level, s_fixed, t_fixed);
  }
  const float f = lod - static_cast<float>(l0);
  const float va = sample_bilinear_fixed(l0, s_fixed, t_fixed);
  const float vb = sample_bilinear_fixed(l0 + 1, s_fixed, t_fixed);
  return va + f * (vb - va);
}

inline float Texture::sample_trilinear(float s, float t, float lod) const {
  constexpr auto one = static_cast<float>(1 << kFixedBits);
  return sample_trilinear_fixed(static_cast<int>(std::floor(s * one)), static_cast<int>(std::floor(t * one)), lod);
}

}  // namespace edgeflight::sim
