// Synthetic camera frames with exactly known motion, rendered from a real photo (shared by the
// EdgeFlow tests and benchmarks so the renderer exists once).
//
// Model: every output pixel integrates (box filter) the photo over a square of `scale` x `scale`
// photo pixels, the photo taken as piecewise constant per pixel; the result is rounded to 8 bit.
// This is an ideal area-sampling sensor, so a sub-pixel shift of the window is rendered exactly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/dataset/image_io.hpp"
#include "edgeflight/edgeflow/edgeflow.hpp"

namespace edgeflight::edgeflow::testing {

struct Photo {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;  // row-major gray levels
};

// Directory of the CC0 photos shipped with scikit-image (gravel, grass, brick).
std::string photo_path(const std::string& name);
bool load_photo(const std::string& path, Photo& out, std::string& error);

// Output (w x h) whose pixel (i, j) covers photo [x0 + i*scale, x0 + (i+1)*scale) x
// [y0 + j*scale, ...). Precondition (asserted with a false return): window inside the photo.
bool render(const Photo& photo, double x0, double y0, double scale, int w, int h, dataset::GrayImage& out);

struct Motion {
  double vx_px = 0.0;  // content motion per frame in OUTPUT pixels (+x: content toward +x)
  double vy_px = 0.0;
  double scale = 2.0;  // photo pixels per output pixel
  int width = 128;
  int height = 96;
  int frames = 30;
  double stereo_disparity_px = 0.0;  // > 0: also render a right image, x_right = x_left - d
};

struct RenderedSequence {
  std::vector<dataset::GrayImage> left;
  std::vector<dataset::GrayImage> right;  // empty when no stereo was requested
};

// Places the window so the whole path stays inside the photo; false if it cannot.
bool render_sequence(const Photo& photo, const Motion& motion, RenderedSequence& out, std::string& error);

inline ImageView view(const dataset::GrayImage& img) {
  return ImageView{img.pixels.data(), img.width, img.height, img.width};
}

}  // namespace edgeflight::edgeflow::testing
