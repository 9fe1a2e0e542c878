// Basic EdgeFlow types and limits: the bottom of the core. Headers that need them include this
// one, never the EdgeFlow facade (edgeflow.hpp).
#pragma once

#include <cstdint>

namespace edgeflight::edgeflow {

// Non-owning 8-bit grayscale image, row-major; stride in bytes (>= width).
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;
};

// Pixel shift (content motion convention, +x = content toward +x).
struct Shift {
  float x_px = 0.f;
  float y_px = 0.f;
};

// The two histograms: kX = hist_x (one bin per column, rows summed; gives the flow along x),
// kY = hist_y (one bin per row, columns summed).
enum class Axis : std::uint8_t { kX, kY };

inline constexpr Axis other_axis(Axis a) { return a == Axis::kX ? Axis::kY : Axis::kX; }

enum class GradientKind : std::uint8_t {
  kCentralDifference,  // |I(x+1) - I(x-1)| (the reference definition)
  kSobel,              // |3x3 Sobel| (the paper's filter)
};

enum class SubpixelMethod : std::uint8_t {
  kParabola,     // parabola through the SAD minimum and its two neighbours (default)
  kEquiangular,  // symmetric V ("equiangular line") fit; unbiased for V-shaped SAD costs
};

enum class LineFitKind : std::uint8_t {
  kOls,      // plain least squares over every matched position (the paper's fit)
  kTrimmed,  // least squares, then one pass without the positions whose residual is an outlier
};

// Histogram sample type for computation. int32 because Sobel column sums exceed uint16
// (96 rows * 1020 = 97920) and 640x480 central-difference sums exceed it (480 * 255 = 122400).
// The ring stores uint16 (sum >> s, s chosen so the largest possible sum fits: s = 0 for 128x96
// central difference, 1 for 128x96 Sobel), which halves the state.
using HistValue = std::int32_t;

// Largest image (fixed stack accumulators in the histogram and matching kernels).
inline constexpr int kMaxImageWidth = 640;
inline constexpr int kMaxImageHeight = 480;
inline constexpr int kMaxSearch = 32;          // D
inline constexpr int kMaxHalfWindow = 64;      // W
inline constexpr int kMaxDisparityRange = 128;  // d_max - d_min + 1
inline constexpr int kMaxHorizon = 64;         // N

}  // namespace edgeflight::edgeflow
