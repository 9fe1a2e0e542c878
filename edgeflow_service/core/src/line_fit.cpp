#include "edgeflow/line_fit.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::edgeflow {
namespace {

// Sums in the centred abscissa u = x - x_c (well conditioned; the centre value is the fitted
// offset directly). Residual from the closed form SS_res = Cvv - slope * Cuv.
struct Sums {
  double su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
  int n = 0;
  void add(double u, double v, double sign) {
    su += sign * u;
    sv += sign * v;
    suu += sign * u * u;
    suv += sign * u * v;
    svv += sign * v * v;
  }
};

// Four interleaved partial sums: the adds of one accumulator form a serial chain (FP add
// latency), four chains run in parallel.
Sums accumulate(const float* values, const std::uint8_t* valid, int length, double xc) {
  Sums p[4];
  int x = 0;
  for (; x + 4 <= length; x += 4) {
    for (int k = 0; k < 4; ++k) {
      if (valid[x + k] == 0) continue;
      p[k].add(x + k - xc, values[x + k], 1.0);
      ++p[k].n;
    }
  }
  for (; x < length; ++x) {
    if (valid[x] == 0) continue;
    p[0].add(x - xc, values[x], 1.0);
    ++p[0].n;
  }
  Sums s;
  for (const Sums& q : p) {
    s.su += q.su;
    s.sv += q.sv;
    s.suu += q.suu;
    s.suv += q.suv;
    s.svv += q.svv;
    s.n += q.n;
  }
  return s;
}

LineFit solve(const Sums& s, double xc) {
  LineFit fit;
  fit.count = s.n;
  if (s.n < 2) return fit;
  const double mu = s.su / s.n;
  const double mv = s.sv / s.n;
  const double cuu = s.suu - s.su * mu;
  const double cuv = s.suv - s.su * mv;
  const double cvv = s.svv - s.sv * mv;
  if (!(cuu > 0.0)) return fit;
  fit.slope = cuv / cuu;
  fit.centre_value = mv - fit.slope * mu;
  fit.intercept = fit.centre_value - fit.slope * xc;
  fit.rms_residual = std::sqrt(std::max(0.0, cvv - fit.slope * cuv) / s.n);
  fit.valid = std::isfinite(fit.slope) && std::isfinite(fit.centre_value);
  return fit;
}

}  // namespace

LineFit fit_line(const float* values, const std::uint8_t* valid, int length) {
  const double xc = 0.5 * (length - 1);
  return solve(accumulate(values, valid, length, xc), xc);
}

LineFit fit_line_trimmed(const float* values, std::uint8_t* valid, int length, double trim_sigma,
                         double trim_floor) {
  const double xc = 0.5 * (length - 1);
  Sums sums = accumulate(values, valid, length, xc);
  const LineFit first = solve(sums, xc);
  if (!first.valid) return first;
  const auto limit = static_cast<float>(std::max(trim_sigma * first.rms_residual, trim_floor));
  const auto c = static_cast<float>(first.centre_value);
  const auto sl = static_cast<float>(first.slope);
  const auto xcf = static_cast<float>(xc);
  const auto outlier = [&](int x) { return std::abs(values[x] - (c + sl * (static_cast<float>(x) - xcf))) > limit; };
  // Refit by taking the outliers out of the sums (no second pass over all positions). Removed
  // positions are marked 2 first so the rare "fewer than 2 left" case can be undone.
  int removed = 0;
  for (int x = 0; x < length; ++x) {
    if (valid[x] != 0 && outlier(x)) {
      valid[x] = 2;
      sums.add(x - xc, values[x], -1.0);
      --sums.n;
      ++removed;
    }
  }
  if (removed == 0) return first;
  const bool keep_first = sums.n < 2;
  for (int x = 0; x < length; ++x) {
    if (valid[x] == 2) valid[x] = keep_first ? 1 : 0;
  }
  return keep_first ? first : solve(sums, xc);
}

}  // namespace edgeflight::edgeflow
