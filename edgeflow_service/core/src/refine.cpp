#include "edgeflow/refine.hpp"

#include <cmath>

namespace edgeflight::edgeflow {
namespace {

struct Sample {
  double value = 0.0;
  double slope = 0.0;
};

// Catmull-Rom at position p in [1, length-2).
inline Sample sample(const HistValue* h, double p) {
  const int i = static_cast<int>(p);  // p >= 1: truncation is floor
  const double t = p - i;
  const double p0 = h[i - 1], p1 = h[i], p2 = h[i + 1], p3 = h[i + 2];
  const double a = -0.5 * p0 + 1.5 * p1 - 1.5 * p2 + 0.5 * p3;
  const double b = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3;
  const double c = -0.5 * p0 + 0.5 * p2;
  return Sample{((a * t + b) * t + c) * t + p1, (3.0 * a * t + 2.0 * b) * t + c};
}

}  // namespace

LineFit refine_line(const HistValue* prev, const HistValue* cur, int length, const std::uint8_t* valid,
                    const LineFit& start, int iterations) {
  if (!start.valid || length < 6) return start;
  const double xc = 0.5 * (length - 1);
  double centre = start.centre_value;
  double slope = start.slope;
  const double p_max = length - 3.0;
  for (int it = 0; it < iterations; ++it) {
    double h00 = 0, h01 = 0, h11 = 0, g0 = 0, g1 = 0;
    int n = 0;
    for (int x = 0; x < length; ++x) {
      if (valid[x] == 0) continue;
      const double u = x - xc;
      const double p = x + centre + slope * u;
      if (!(p >= 1.0) || !(p < p_max)) continue;
      const Sample q = sample(cur, p);
      const double r = q.value - prev[x];
      const double gg = q.slope * q.slope;
      h00 += gg;
      h01 += gg * u;
      h11 += gg * u * u;
      g0 += q.slope * r;
      g1 += q.slope * r * u;
      ++n;
    }
    const double det = h00 * h11 - h01 * h01;
    if (n < 3 || !(det > 0.0)) break;
    const double dc = -(h11 * g0 - h01 * g1) / det;
    const double ds = -(h00 * g1 - h01 * g0) / det;
    if (!std::isfinite(dc) || !std::isfinite(ds) || std::abs(centre + dc - start.centre_value) >= 1.0) break;
    centre += dc;
    slope += ds;
  }
  LineFit out = start;
  out.centre_value = centre;
  out.slope = slope;
  out.intercept = centre - slope * xc;
  return out;
}

}  // namespace edgeflight::edgeflow
