#include "edgeflight/edgeflow_test/synthetic.hpp"

#include <algorithm>
#include <cmath>

namespace edgeflight::edgeflow::testing {

std::string photo_path(const std::string& name) {
  return "/usr/lib/python3/dist-packages/skimage/data/" + name;
}

bool load_photo(const std::string& path, Photo& out, std::string& error) {
  dataset::GrayImage img;
  if (!dataset::read_image(path, img, error)) return false;
  out.width = img.width;
  out.height = img.height;
  out.pixels.assign(img.pixels.begin(), img.pixels.end());
  return true;
}

namespace {

// Overlap weights of [a, a + len) with photo cells [k, k+1); first cell index in `first`.
void box_weights(double a, double len, int& first, std::vector<double>& w) {
  const double b = a + len;
  first = static_cast<int>(std::floor(a));
  const int last = static_cast<int>(std::ceil(b)) - 1;
  w.assign(static_cast<std::size_t>(last - first + 1), 0.0);
  for (int k = first; k <= last; ++k) {
    w[static_cast<std::size_t>(k - first)] = std::max(0.0, std::min<double>(b, k + 1) - std::max<double>(a, k));
  }
}

}  // namespace

bool render(const Photo& photo, double x0, double y0, double scale, int w, int h, dataset::GrayImage& out) {
  if (x0 < 0 || y0 < 0 || x0 + w * scale > photo.width || y0 + h * scale > photo.height || scale <= 0) {
    return false;
  }
  out.width = w;
  out.height = h;
  out.pixels.assign(static_cast<std::size_t>(w) * h, 0);
  std::vector<int> fx(static_cast<std::size_t>(w));
  std::vector<std::vector<double>> wx(static_cast<std::size_t>(w));
  for (int i = 0; i < w; ++i) box_weights(x0 + i * scale, scale, fx[i], wx[i]);
  std::vector<double> wy;
  const double norm = 1.0 / (scale * scale);
  for (int j = 0; j < h; ++j) {
    int fy = 0;
    box_weights(y0 + j * scale, scale, fy, wy);
    for (int i = 0; i < w; ++i) {
      double acc = 0.0;
      for (std::size_t b = 0; b < wy.size(); ++b) {
        const int py = std::min(fy + static_cast<int>(b), photo.height - 1);
        const float* row = photo.pixels.data() + static_cast<std::size_t>(py) * photo.width;
        double racc = 0.0;
        for (std::size_t a = 0; a < wx[i].size(); ++a) {
          racc += wx[i][a] * row[std::min(fx[i] + static_cast<int>(a), photo.width - 1)];
        }
        acc += wy[b] * racc;
      }
      out.pixels[static_cast<std::size_t>(j) * w + i] =
          static_cast<std::uint8_t>(std::clamp(std::lround(acc * norm), 0L, 255L));
    }
  }
  return true;
}

bool render_sequence(const Photo& photo, const Motion& m, RenderedSequence& out, std::string& error) {
  out.left.clear();
  out.right.clear();
  const double s = m.scale;
  // Content moving +v means the window moves -v (in photo units: -v*scale per frame).
  const double travel_x = std::abs(m.vx_px) * (m.frames - 1) * s;
  const double travel_y = std::abs(m.vy_px) * (m.frames - 1) * s;
  const double stereo_x = std::max(0.0, m.stereo_disparity_px) * s;
  const double need_x = m.width * s + travel_x + stereo_x;
  const double need_y = m.height * s + travel_y;
  if (need_x > photo.width || need_y > photo.height) {
    error = "motion does not fit the photo";
    return false;
  }
  // Start centred in the available slack so that both directions have margin.
  const double slack_x = photo.width - need_x;
  const double slack_y = photo.height - need_y;
  const double x_start = 0.5 * slack_x + (m.vx_px > 0 ? travel_x : 0.0);
  const double y_start = 0.5 * slack_y + (m.vy_px > 0 ? travel_y : 0.0);
  for (int t = 0; t < m.frames; ++t) {
    const double x0 = x_start - m.vx_px * t * s;
    const double y0 = y_start - m.vy_px * t * s;
    dataset::GrayImage img;
    if (!render(photo, x0, y0, s, m.width, m.height, img)) {
      error = "render out of bounds";
      return false;
    }
    out.left.push_back(std::move(img));
    if (m.stereo_disparity_px > 0.0) {
      // The right camera sees a point at x_R = x_L - d: its window sits d pixels further right.
      dataset::GrayImage r;
      if (!render(photo, x0 + m.stereo_disparity_px * s, y0, s, m.width, m.height, r)) {
        error = "render out of bounds (right)";
        return false;
      }
      out.right.push_back(std::move(r));
    }
  }
  return true;
}

}  // namespace edgeflight::edgeflow::testing
