#pragma once
// Minimal, dependency-free line-plot rasteriser (PNG through ef_dataset's write_png_rgb): stacked
// panels, each with several coloured series, axes with "nice" ticks and numeric labels in a built-in
// 5x7 bitmap font, a legend and a title. Meant for evaluation/report figures, not for interaction.
//
//   Figure fig; fig.title = "take3";
//   Panel& p = fig.panels.emplace_back(); p.y_label = "vx [m/s]";
//   p.series.push_back({"EdgeFlow", t, vx, kBlue});
//   std::string err; write_figure_png("out.png", fig, err);
//
// Non-finite points break a line (gaps), they are never drawn.
#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/dataset/image_io.hpp"

namespace edgeflight::plot {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Color&) const = default;
};
inline constexpr Color kBlack{0, 0, 0};
inline constexpr Color kWhite{255, 255, 255};
inline constexpr Color kGrid{225, 225, 225};
inline constexpr Color kBlue{31, 119, 180};
inline constexpr Color kOrange{255, 127, 14};
inline constexpr Color kGreen{44, 160, 44};
inline constexpr Color kRed{214, 39, 40};
inline constexpr Color kPurple{148, 103, 189};
inline constexpr Color kGray{127, 127, 127};

struct Series {
  std::string label;  // empty: not in the legend
  std::vector<double> x;
  std::vector<double> y;
  Color color = kBlue;
  int thickness_px = 1;
};

struct Panel {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  // Axis ranges; when min >= max (the default) the range is taken from the data (with a margin
  // and rounded to ticks).
  double x_min = 0.0, x_max = 0.0;
  double y_min = 0.0, y_max = 0.0;
};

struct Figure {
  std::string title;
  int width_px = 1000;
  int panel_height_px = 260;
  std::vector<Panel> panels;
};

// Where a panel's data area ended up and how data maps to pixels (exposed for tests and overlays).
struct PanelLayout {
  int left = 0, top = 0, right = 0, bottom = 0;  // data area, inclusive pixel bounds
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  double to_px_x(double x) const { return left + (x - x_min) / (x_max - x_min) * (right - left); }
  double to_px_y(double y) const { return bottom - (y - y_min) / (y_max - y_min) * (bottom - top); }
};

std::vector<PanelLayout> layout_figure(const Figure& fig);
// Renders; `layouts` (optional) receives layout_figure's result.
dataset::RgbImage render_figure(const Figure& fig, std::vector<PanelLayout>* layouts = nullptr);
bool write_figure_png(const std::string& path, const Figure& fig, std::string& error);

// "Nice" tick positions (1, 2, 5 x 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
// Tick label text with just enough decimals for `step`.
std::string tick_label(double value, double step);

// Drawing primitives on an RGB image (clipped to the image).
void draw_text(dataset::RgbImage& img, int x, int y, const std::string& text, Color color, int scale = 1);
int text_width_px(const std::string& text, int scale = 1);
void draw_line(dataset::RgbImage& img, double x0, double y0, double x1, double y1, Color color, int thickness_px = 1,
               int clip_left = 0, int clip_top = 0, int clip_right = -1, int clip_bottom = -1);
void fill_rect(dataset::RgbImage& img, int x0, int y0, int x1, int y1, Color color);

}  // namespace edgeflight::plot
