#pragma once
// Line plots for evaluation and report figures, drawn with cairo: stacked panels, each with several
// coloured series, antialiased lines, axes with round-number ticks, a legend, axis labels and a
// title in a real sans-serif font. The output format follows the file name: .png (raster), .svg
// or .pdf (vector, for papers). Meant for figures, not for interaction.
//
//   Figure fig; fig.title = "Velocity — take3";
//   Panel& p = fig.panels.emplace_back(); p.y_label = "v_x [m/s]"; p.x_label = "time [s]";
//   p.series.push_back({"EdgeFlow", t, vx, kBlue});
//   std::string err; write_figure("out.pdf", fig, err);
//
// Non-finite points break a line (gaps), they are never drawn. Sizes (_px) are pixels for PNG and
// points (1/72 in) for SVG and PDF, so a figure has the same proportions in every format.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace edgeflight::plot {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Color&) const = default;
};
inline constexpr Color kBlack{0, 0, 0};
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
  double line_width_px = 1.5;
};

struct Panel {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  // Axis ranges; when min >= max (the default) the range is taken from the data (with headroom
  // on y).
  double x_min = 0.0, x_max = 0.0;
  double y_min = 0.0, y_max = 0.0;
};

struct Figure {
  std::string title;  // empty: no title band
  int width_px = 1000;
  int panel_height_px = 260;
  std::vector<Panel> panels;
};

// Where a panel's data area ended up and how data maps to it (exposed for tests).
struct PanelLayout {
  int left = 0, top = 0, right = 0, bottom = 0;  // data area [px]
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  double to_x(double x) const { return left + (x - x_min) / (x_max - x_min) * (right - left); }
  double to_y(double y) const { return bottom - (y - y_min) / (y_max - y_min) * (bottom - top); }
};
struct FigureLayout {
  int width_px = 0, height_px = 0;
  int title_bottom_px = 0;  // the title band is rows [0, title_bottom_px); 0 without a title
  std::vector<PanelLayout> panels;
};
FigureLayout layout_figure(const Figure& fig);

enum class Format { kPng, kSvg, kPdf };
// The format a file name's extension names (.png, .svg, .pdf, any case); nullopt otherwise.
std::optional<Format> format_from_path(const std::string& path);
// "" when `path` names a supported format, else a one-line reason (for command-line validators).
std::string check_plot_path(const std::string& path);
inline constexpr const char* kFormatsText = "PNG, SVG or PDF by the file name's extension";

// Draws `fig` into `path` in the format its extension names; false with `error` set when the
// extension is unsupported or the file cannot be written.
bool write_figure(const std::string& path, const Figure& fig, std::string& error);

// "Nice" tick positions (1, 2, 5 x 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
// Tick label text with just enough decimals for `step`.
std::string tick_label(double value, double step);

}  // namespace edgeflight::plot
