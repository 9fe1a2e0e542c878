// Edge-feature histograms (paper Sec. II-A).
//
// Inputs : 8-bit image view (width, height >= 3, <= 640x480), gradient kind.
// Outputs: hist_x[0..width-1], hist_y[0..height-1]; both ends are 0.
//   central difference: hist_x[x] = sum over ALL rows y of |I(x+1,y) - I(x-1,y)|
//                       hist_y[y] = sum over ALL columns x of |I(x,y+1) - I(x,y-1)|
//   Sobel (3x3):        hist_x[x] = sum over rows 1..h-2 of |Gx(x,y)|, hist_y likewise with |Gy|;
//                       |G| <= 1020 per pixel, i.e. 4x the central-difference gain on a ramp.
// No allocation (fixed stack accumulators; that is why sizes are capped at kMaxImageWidth).
#pragma once

#include <cstdint>

#include "edgeflight/edgeflow/types.hpp"

namespace edgeflight::edgeflow {

// Gain of the gradient on a unit ramp relative to the central difference (texture normalisation).
inline constexpr int gradient_gain(GradientKind kind) { return kind == GradientKind::kSobel ? 4 : 1; }

// Number of image rows (columns) summed into each hist_x (hist_y) bin.
inline int summed_rows(GradientKind kind, int height) {
  return kind == GradientKind::kSobel ? height - 2 : height;
}

// Preconditions (checked by the caller, not here): img.data valid, 3 <= width <= kMaxImageWidth,
// 3 <= height <= kMaxImageHeight, stride >= width.
void edge_histograms(const ImageView& img, GradientKind kind, HistValue* hist_x, HistValue* hist_y);
void edge_histogram_x(const ImageView& img, GradientKind kind, HistValue* hist_x);

// Cumulative edge strips with the same gradient as the histograms; they let the caller remove the
// rows (columns) that entered or left the view from a histogram (cross-axis compensation).
// For k = 1..depth (row k-1 of each output, row stride `sx` resp. `sy`):
//   top[k][x]    = sum over the FIRST k summed rows of |gx(x, y)|  (the part of hist_x they give)
//   bottom[k][x] = sum over the LAST k summed rows
//   left[k][y]   = sum over the first k summed columns of |gy(x, y)|  (part of hist_y)
//   right[k][y]  = sum over the last k summed columns
// Summed rows/columns: all for central difference, 1..h-2 / 1..w-2 for Sobel. Stored >> shift
// (the same scaling as the stored histograms). Null outputs are skipped. depth <= 32.
void edge_strips(const ImageView& img, GradientKind kind, int depth, int shift, std::uint16_t* top,
                 std::uint16_t* bottom, int sx, std::uint16_t* left, std::uint16_t* right, int sy);

// Band histograms (long-horizon cross-axis compensation): out_x[x] = the part of hist_x summed
// over rows [r0, r1) only, out_y[y] = the part of hist_y summed over columns [c0, c1) only (each
// intersected with the summed rows / columns). Full precision; ends 0. Empty band -> all 0.
void edge_band_x(const ImageView& img, GradientKind kind, int r0, int r1, HistValue* out_x);
void edge_band_y(const ImageView& img, GradientKind kind, int c0, int c1, HistValue* out_y);
// The band of one histogram: edge_band_x over rows [l0, l1) for Axis::kX, edge_band_y over
// columns [l0, l1) for Axis::kY. One line (l1 = l0 + 1) is that line's gradient magnitudes.
void edge_band(const ImageView& img, GradientKind kind, Axis axis, int l0, int l1, HistValue* out);

}  // namespace edgeflight::edgeflow
