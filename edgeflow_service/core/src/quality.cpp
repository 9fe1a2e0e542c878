#include "edgeflight/edgeflow/quality.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::edgeflow {

float axis_quality(const QualityInput& in) {
  const auto unit = [](double v) { return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0; };
  const double contrast = unit(in.contrast);
  const double texture = in.texture_ref > 0.f ? unit(in.texture_per_px / in.texture_ref) : 0.0;
  const double r = in.residual_ref_px > 0.f ? in.rms_residual_px / in.residual_ref_px : 0.0;
  const double fit = std::isfinite(r) ? 1.0 / (1.0 + r * r) : 0.0;
  return static_cast<float>(unit(contrast * texture * fit * unit(in.coverage)));
}

}  // namespace edgeflight::edgeflow
