#include "edgeflow/line_fit.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::edgeflow {

LineFit fit_line(const float* values, const std::uint8_t* valid, int length) {
  LineFit fit;
  // One pass of sums in the centred abscissa u = x - x_c (well conditioned; the centre value is
  // the fitted offset directly). Residual from the closed form SS_res = Svv - slope * Suv.
  // (A branch-free 4-lane vector-extension variant measured slower: element inserts.)
  const double xc = 0.5 * (length - 1);
  double su = 0.0, sv = 0.0, suu = 0.0, suv = 0.0, svv = 0.0;
  int n = 0;
  for (int x = 0; x < length; ++x) {
    if (valid[x] == 0) continue;
    const double u = x - xc;
    const double v = values[x];
    su += u;
    sv += v;
    suu += u * u;
    suv += u * v;
    svv += v * v;
    ++n;
  }
  fit.count = n;
  if (n < 2) return fit;
  const double mu = su / n;
  const double mv = sv / n;
  const double cuu = suu - su * mu;
  const double cuv = suv - su * mv;
  const double cvv = svv - sv * mv;
  if (!(cuu > 0.0)) return fit;
  fit.slope = cuv / cuu;
  fit.centre_value = mv - fit.slope * mu;
  fit.intercept = fit.centre_value - fit.slope * xc;
  fit.rms_residual = std::sqrt(std::max(0.0, cvv - fit.slope * cuv) / n);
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
