#include "edgeflow/line_fit.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::edgeflow {

LineFit fit_line(const float* values, const std::uint8_t* valid, int length) {
  LineFit fit;
  // Centred abscissa u = x - x_c keeps the normal equations well conditioned and gives the
  // centre value directly as the fitted offset.
  const double xc = 0.5 * (length - 1);
  double su = 0.0, sv = 0.0;
  int n = 0;
  for (int x = 0; x < length; ++x) {
    if (valid[x] == 0) continue;
    su += x - xc;
    sv += values[x];
    ++n;
  }
  fit.count = n;
  if (n < 2) return fit;
  const double mu = su / n;
  const double mv = sv / n;
  double suu = 0.0, suv = 0.0;
  for (int x = 0; x < length; ++x) {
    if (valid[x] == 0) continue;
    const double du = (x - xc) - mu;
    suu += du * du;
    suv += du * (values[x] - mv);
  }
  if (!(suu > 0.0)) return fit;
  fit.slope = suv / suu;
  fit.centre_value = mv - fit.slope * mu;
  fit.intercept = fit.centre_value - fit.slope * xc;
  double sr = 0.0;
  for (int x = 0; x < length; ++x) {
    if (valid[x] == 0) continue;
    const double r = values[x] - (fit.centre_value + fit.slope * (x - xc));
    sr += r * r;
  }
  fit.rms_residual = std::sqrt(sr / n);
  fit.valid = std::isfinite(fit.slope) && std::isfinite(fit.centre_value);
  return fit;
}

LineFit fit_line_trimmed(const float* values, std::uint8_t* valid, int length, double trim_sigma,
                         double trim_floor) {
  const LineFit first = fit_line(values, valid, length);
  if (!first.valid) return first;
  const double limit = std::max(trim_sigma * first.rms_residual, trim_floor);
  const double xc = 0.5 * (length - 1);
  const auto outlier = [&](int x) {
    return std::abs(values[x] - (first.centre_value + first.slope * (x - xc))) > limit;
  };
  int removed = 0;
  for (int x = 0; x < length; ++x) {
    if (valid[x] != 0 && outlier(x)) ++removed;
  }
  if (removed == 0 || first.count - removed < 2) return first;
  for (int x = 0; x < length; ++x) {
    if (valid[x] != 0 && outlier(x)) valid[x] = 0;
  }
  return fit_line(values, valid, length);
}

}  // namespace edgeflight::edgeflow
