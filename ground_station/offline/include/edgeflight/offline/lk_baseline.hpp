#pragma once
// Lucas-Kanade baseline of the paper (Shi-Tomasi corners + single-level pyramidal LK), only
// compiled with OpenCV (EF_HAVE_OPENCV). Parameters are OpenCV's usual defaults, not tuned here.
#include <cstdint>

namespace edgeflight::offline {

struct LkParams {
  int max_corners = 100;
  double quality_level = 0.01;
  double min_distance_px = 5.0;
  int window_px = 21;
  int max_level = 0;  // single pyramid level, as in the paper
};

struct LkFlow {
  bool valid = false;
  double flow_x_px = 0.0, flow_y_px = 0.0;  // mean displacement of tracked corners (content motion)
  int corners = 0, tracked = 0;
  double compute_us = 0.0;
};

// 8-bit gray images, row-major, stride == width.
LkFlow lk_flow(const std::uint8_t* prev, const std::uint8_t* cur, int width, int height, const LkParams& params);

}  // namespace edgeflight::offline
