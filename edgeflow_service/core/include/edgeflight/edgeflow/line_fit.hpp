// Least-squares line through per-position displacements (paper Sec. II-A).
//
// Input : values[0..length-1] with valid flags. Output: d(x) ~= slope*x + intercept, the value at
// the histogram centre x_c = (length-1)/2 (the translational flow; NOT the intercept at x = 0),
// and the RMS residual. Needs >= 2 valid positions.
#pragma once

#include <cstdint>

namespace edgeflight::edgeflow {

struct LineFit {
  bool valid = false;
  int count = 0;
  double slope = 0.0;         // divergence [px/px]
  double intercept = 0.0;     // value at x = 0
  double centre_value = 0.0;  // value at x = (length-1)/2
  double rms_residual = 0.0;
};

LineFit fit_line(const float* values, const std::uint8_t* valid, int length);

// fit_line, then one trimming pass: positions whose residual exceeds
// max(trim_sigma * rms, trim_floor) are dropped (valid[] is updated) and the line refitted.
// Keeps false matches (repeated texture, new content at the border) from dragging the fit.
LineFit fit_line_trimmed(const float* values, std::uint8_t* valid, int length, double trim_sigma = 2.5,
                         double trim_floor = 0.5);

}  // namespace edgeflight::edgeflow
