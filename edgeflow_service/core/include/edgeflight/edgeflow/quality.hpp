// Per-axis quality in [0, 1]:
//   q = contrast * texture * fit
//   contrast = mean over valid positions of (mean SAD cost - min SAD cost) / mean SAD cost
//              (how much deeper the best match is than a random one; 0 = flat cost)
//   texture  = min(1, g / texture_ref), g = mean |gradient| per pixel [gray levels] of the
//              current histogram (histogram mean / summed rows / gradient gain)
//   fit      = 1 / (1 + (rms / residual_ref)^2), rms = line-fit residual [px over the horizon]
// times the fraction of positions that were valid after trimming (coverage).
#pragma once

namespace edgeflight::edgeflow {

struct QualityInput {
  float contrast = 0.f;
  float texture_per_px = 0.f;
  float rms_residual_px = 0.f;
  float coverage = 0.f;  // valid positions / positions that could be valid
  float texture_ref = 4.f;
  float residual_ref_px = 0.5f;
};

float axis_quality(const QualityInput& in);

}  // namespace edgeflight::edgeflow
