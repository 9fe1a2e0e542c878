#include "edgeflight/plot/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace edgeflight::plot {
namespace {

constexpr int kGlyphW = 5;
constexpr int kGlyphH = 7;
constexpr int kAdvance = 6;  // glyph + 1 px spacing

struct Glyph {
  char c;
  std::uint8_t rows[kGlyphH];  // bit 4 = leftmost column
};

// Classic 5x7 shapes; lower case is drawn as upper case (labels stay legible, the table stays small).
constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}}, {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}}, {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}}, {'[', {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}},
    {']', {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}}, {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}}, {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}}, {'*', {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}},
    {'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}}, {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
    {'|', {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}}, {'\'', {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}},
    {'#', {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}}, {'!', {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}},
    {'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}}, {' ', {0, 0, 0, 0, 0, 0, 0}},
};

const Glyph* find_glyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kFont)
    if (g.c == c) return &g;
  return find_glyph('?');
}

void put(dataset::RgbImage& img, int x, int y, Color c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  std::uint8_t* p = img.pixels.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x)) * 3;
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

void data_range(const Panel& p, bool x_axis, double& lo, double& hi) {
  lo = x_axis ? p.x_min : p.y_min;
  hi = x_axis ? p.x_max : p.y_max;
  if (lo < hi) return;
  lo = INFINITY;
  hi = -INFINITY;
  for (const Series& s : p.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const double v = x_axis ? s.x[i] : s.y[i];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(lo <= hi)) {
    lo = 0.0;
    hi = 1.0;
    return;
  }
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::max(0.5, std::abs(hi) * 0.1);
    lo -= pad;
    hi += pad;
    return;
  }
  if (!x_axis) {  // headroom so curves do not sit on the frame
    const double m = 0.05 * (hi - lo);
    lo -= m;
    hi += m;
  }
}

constexpr int kTitleH = 22;
constexpr int kPanelTitleH = 16;
constexpr int kBottomMargin = 30;
constexpr int kLeftMargin = 62;
constexpr int kRightMargin = 14;

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + step * 1e-9 && ticks.size() < 100; v += step) {
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  int decimals = 0;
  if (step > 0 && std::isfinite(step)) decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 9);
  char buf[64];
  if (std::abs(value) >= 1e6 || (step > 0 && step < 1e-6)) {
    std::snprintf(buf, sizeof(buf), "%.3g", value);  // keep labels short at extreme scales
  } else {
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  }
  return buf;
}

int text_width_px(const std::string& text, int scale) {
  return text.empty() ? 0 : (static_cast<int>(text.size()) * kAdvance - 1) * scale;
}

void draw_text(dataset::RgbImage& img, int x, int y, const std::string& text, Color color, int scale) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const Glyph* g = find_glyph(text[i]);
    const int gx = x + static_cast<int>(i) * kAdvance * scale;
    for (int r = 0; r < kGlyphH; ++r)
      for (int c = 0; c < kGlyphW; ++c)
        if ((g->rows[r] >> (kGlyphW - 1 - c)) & 1)
          for (int sy = 0; sy < scale; ++sy)
            for (int sx = 0; sx < scale; ++sx) put(img, gx + c * scale + sx, y + r * scale + sy, color);
  }
}

void fill_rect(dataset::RgbImage& img, int x0, int y0, int x1, int y1, Color color) {
  for (int y = std::max(0, y0); y <= std::min(img.height - 1, y1); ++y)
    for (int x = std::max(0, x0); x <= std::min(img.width - 1, x1); ++x) put(img, x, y, color);
}

void draw_line(dataset::RgbImage& img, double x0, double y0, double x1, double y1, Color color, int thickness,
               int cl, int ct, int cr, int cb) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  if (cr < 0) cr = img.width - 1;
  if (cb < 0) cb = img.height - 1;
  // Keep absurd coordinates (a point far outside the range) from making the walk endless.
  const double lim = 4.0 * (img.width + img.height);
  x0 = std::clamp(x0, -lim, lim);
  x1 = std::clamp(x1, -lim, lim);
  y0 = std::clamp(y0, -lim, lim);
  y1 = std::clamp(y1, -lim, lim);
  const int steps = std::max(1, static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))));
  const int half = (std::max(1, thickness) - 1) / 2;
  const int extra = std::max(1, thickness) - 1 - half;
  for (int k = 0; k <= steps; ++k) {
    const double f = static_cast<double>(k) / steps;
    const int px = static_cast<int>(std::lround(x0 + f * (x1 - x0)));
    const int py = static_cast<int>(std::lround(y0 + f * (y1 - y0)));
    for (int dy = -half; dy <= extra; ++dy)
      for (int dx = -half; dx <= extra; ++dx) {
        const int xx = px + dx, yy = py + dy;
        if (xx >= cl && xx <= cr && yy >= ct && yy <= cb) put(img, xx, yy, color);
      }
  }
}

std::vector<PanelLayout> layout_figure(const Figure& fig) {
  std::vector<PanelLayout> out;
  int y = fig.title.empty() ? 4 : kTitleH;
  for (const Panel& p : fig.panels) {
    PanelLayout l;
    l.left = kLeftMargin;
    l.right = fig.width_px - kRightMargin;
    l.top = y + kPanelTitleH;
    l.bottom = y + fig.panel_height_px - kBottomMargin;
    data_range(p, true, l.x_min, l.x_max);
    data_range(p, false, l.y_min, l.y_max);
    out.push_back(l);
    y += fig.panel_height_px;
  }
  return out;
}

dataset::RgbImage render_figure(const Figure& fig, std::vector<PanelLayout>* layouts_out) {
  const std::vector<PanelLayout> layouts = layout_figure(fig);
  dataset::RgbImage img;
  img.width = std::max(fig.width_px, kLeftMargin + kRightMargin + 10);
  img.height = (fig.title.empty() ? 4 : kTitleH) + fig.panel_height_px * static_cast<int>(fig.panels.size()) + 4;
  img.pixels.assign(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 3, 255);
  if (!fig.title.empty()) draw_text(img, (img.width - text_width_px(fig.title, 2)) / 2, 4, fig.title, kBlack, 2);
  for (std::size_t pi = 0; pi < fig.panels.size(); ++pi) {
    const Panel& p = fig.panels[pi];
    const PanelLayout& l = layouts[pi];
    // Grid and ticks.
    const std::vector<double> xt = nice_ticks(l.x_min, l.x_max, 10);
    const std::vector<double> yt = nice_ticks(l.y_min, l.y_max, 5);
    const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
    const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
    for (double v : xt) {
      const int px = static_cast<int>(std::lround(l.to_px_x(v)));
      draw_line(img, px, l.top, px, l.bottom, kGrid);
      draw_line(img, px, l.bottom, px, l.bottom + 4, kBlack);
      const std::string s = tick_label(v, xstep);
      draw_text(img, px - text_width_px(s) / 2, l.bottom + 7, s, kBlack);
    }
    for (double v : yt) {
      const int py = static_cast<int>(std::lround(l.to_px_y(v)));
      draw_line(img, l.left, py, l.right, py, kGrid);
      draw_line(img, l.left - 4, py, l.left, py, kBlack);
      const std::string s = tick_label(v, ystep);
      draw_text(img, l.left - 7 - text_width_px(s), py - 3, s, kBlack);
    }
    if (l.y_min < 0 && l.y_max > 0) {
      const double py = l.to_px_y(0.0);
      draw_line(img, l.left, py, l.right, py, kGray);
    }
    // Series, clipped to the data area.
    for (const Series& s : p.series) {
      const std::size_t n = std::min(s.x.size(), s.y.size());
      bool have = false;
      double px0 = 0, py0 = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
          have = false;
          continue;
        }
        const double px = l.to_px_x(s.x[i]), py = l.to_px_y(s.y[i]);
        if (have) {
          draw_line(img, px0, py0, px, py, s.color, s.thickness_px, l.left, l.top, l.right, l.bottom);
        } else {
          draw_line(img, px, py, px, py, s.color, s.thickness_px, l.left, l.top, l.right, l.bottom);
        }
        px0 = px;
        py0 = py;
        have = true;
      }
    }
    // Frame.
    draw_line(img, l.left, l.top, l.right, l.top, kBlack);
    draw_line(img, l.left, l.bottom, l.right, l.bottom, kBlack);
    draw_line(img, l.left, l.top, l.left, l.bottom, kBlack);
    draw_line(img, l.right, l.top, l.right, l.bottom, kBlack);
    // Titles: panel title centred, y label at the top left, x label under the ticks at the right.
    if (!p.title.empty()) draw_text(img, (l.left + l.right - text_width_px(p.title)) / 2, l.top - 12, p.title, kBlack);
    if (!p.y_label.empty()) draw_text(img, 4, l.top - 12, p.y_label, kBlack);
    if (!p.x_label.empty()) draw_text(img, l.right - text_width_px(p.x_label), l.bottom + 18, p.x_label, kBlack);
    // Legend: top right inside the data area.
    int rows = 0, widest = 0;
    for (const Series& s : p.series) {
      if (s.label.empty()) continue;
      ++rows;
      widest = std::max(widest, text_width_px(s.label));
    }
    if (rows > 0) {
      const int w = widest + 30, h = rows * 11 + 6;
      const int x0 = l.right - w - 6, y0 = l.top + 6;
      fill_rect(img, x0, y0, x0 + w, y0 + h, kWhite);
      draw_line(img, x0, y0, x0 + w, y0, kGray);
      draw_line(img, x0, y0 + h, x0 + w, y0 + h, kGray);
      draw_line(img, x0, y0, x0, y0 + h, kGray);
      draw_line(img, x0 + w, y0, x0 + w, y0 + h, kGray);
      int r = 0;
      for (const Series& s : p.series) {
        if (s.label.empty()) continue;
        const int yy = y0 + 4 + r * 11;
        draw_line(img, x0 + 4, yy + 3, x0 + 20, yy + 3, s.color, 2);
        draw_text(img, x0 + 25, yy, s.label, kBlack);
        ++r;
      }
    }
  }
  if (layouts_out != nullptr) *layouts_out = layouts;
  return img;
}

bool write_figure_png(const std::string& path, const Figure& fig, std::string& error) {
  return dataset::write_png_rgb(path, render_figure(fig), error);
}

}  // namespace edgeflight::plot
