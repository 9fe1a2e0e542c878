#include "edgeflight/edgeflow/config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace edgeflight::edgeflow {
namespace {

// Ranges are formatted with ostringstream (string operator+ trips a GCC 12 -Wrestrict false positive).
template <typename T>
[[noreturn]] void bad_key(const char* key, T value, char open, double lo, double hi, char close) {
  std::ostringstream os;
  os << "edgeflow config: " << key << " = " << value << " is invalid; allowed " << open << lo << ", " << hi
     << close;
  throw std::invalid_argument(os.str());
}

void require_int(const char* key, int v, int lo, int hi) {
  if (v < lo || v > hi) bad_key(key, v, '[', lo, hi, ']');
}

void require_open(const char* key, double v, double lo, double hi) {
  if (!std::isfinite(v) || !(v > lo) || !(v < hi)) bad_key(key, v, '(', lo, hi, ')');
}

}  // namespace

int min_histogram_length(const Config& c) { return 2 * (c.half_window + c.search) + 2; }

void Config::validate() const {
  require_int("half_window", half_window, 1, kMaxHalfWindow);
  require_int("search", search, 1, kMaxSearch);
  const int need = min_histogram_length(*this);
  require_int("max_width", max_width, need, kMaxImageWidth);
  require_int("max_height", max_height, need, kMaxImageHeight);
  require_int("horizon_max", horizon_max, 1, kMaxHorizon);
  require_int("refine_iterations", refine_iterations, 0, 10);
  require_open("cross_axis_fraction", cross_axis_fraction, 0.0, 1.0);
  require_int("cross_compensation_px", cross_compensation_px, 0, std::min(kMaxSearch, std::min(max_width, max_height) / 4));
  require_open("cross_compensation_min_px", cross_compensation_min_px, 0.0, 1000.0);
  if (band_compensation_fraction != 0.f) require_open("band_compensation_fraction", band_compensation_fraction, 0.0, 0.5);
  require_open("band_compensation_min_px", band_compensation_min_px, 0.0, 1000.0);
  require_open("baseline_m", baseline_m, 0.0, 10.0);
  require_open("fov_x_rad", fov_x_rad, 0.0, M_PI);
  require_open("fov_y_rad", fov_y_rad, 0.0, M_PI);
  require_int("disparity_min_px", disparity_min_px, -(max_width / 2), max_width / 2);
  require_int("disparity_max_px", disparity_max_px, disparity_min_px + 2,
              std::min(disparity_min_px + kMaxDisparityRange - 1, max_width / 2));
  if (stereo) {
    // The fixed set of compared left bins must keep at least a third of the image.
    const int bins = (max_width - 2 + std::min(disparity_min_px, 0)) - (1 + std::max(disparity_max_px, 0)) + 1;
    if (bins < max_width / 3) {
      std::ostringstream os;
      os << "edgeflow config: disparity_min_px..disparity_max_px = " << disparity_min_px << ".."
         << disparity_max_px << " leaves " << bins << " compared bins; allowed: a range leaving >= max_width/3 = "
         << max_width / 3;
      throw std::invalid_argument(os.str());
    }
  }
  require_open("disparity_offset_px", disparity_offset_px, -max_width / 2.0, max_width / 2.0);
  require_open("min_disparity_px", min_disparity_px, 0.0, max_width / 2.0);
  require_open("texture_ref", texture_ref, 0.0, 1020.0);
  require_open("residual_ref_px", residual_ref_px, 0.0, 100.0);
}

}  // namespace edgeflight::edgeflow
