#include "edgeflight/plot/plot.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>

namespace edgeflight::plot {
namespace {

// Layout [px]: room for the rotated y label and tick labels on the left, tick labels and the x
// label below, the panel title and legend in a band above each data area.
constexpr int kTitleBandPx = 36;
constexpr int kTopPadPx = 6;
constexpr int kPanelTitlePx = 22;
constexpr int kBottomPx = 46;
constexpr int kLeftPx = 78;
constexpr int kRightPx = 16;
constexpr int kMinWidthPx = kLeftPx + kRightPx + 40;
constexpr int kMinPanelHeightPx = kPanelTitlePx + kBottomPx + 40;

constexpr double kTitleFontPx = 16.0;
constexpr double kLabelFontPx = 13.0;
constexpr double kTickFontPx = 11.5;
constexpr double kLegendFontPx = 11.5;
constexpr double kTickLengthPx = 5.0;
constexpr double kSimplifyPx = 0.2;

constexpr Color kInk{30, 30, 30};
constexpr Color kGrid{222, 222, 222};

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

void set_color(cairo_t* cr, Color c) { cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0); }

enum class Align { kStart, kCenter, kEnd };

// Text with its box anchored at (x, y): horizontally by `h`, vertically by `v` (kStart = top,
// kCenter = middle of the font's ascent + descent, kEnd = bottom).
void draw_text(cairo_t* cr, double x, double y, const std::string& s, double size_px, Align h, Align v,
               Color c = kInk) {
  if (s.empty()) return;
  cairo_set_font_size(cr, size_px);
  cairo_text_extents_t te;
  cairo_text_extents(cr, s.c_str(), &te);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double w = te.x_advance;
  const double bx = h == Align::kStart ? x : h == Align::kCenter ? x - w / 2 : x - w;
  const double by = v == Align::kStart    ? y + fe.ascent
                    : v == Align::kCenter ? y + (fe.ascent - fe.descent) / 2
                                          : y - fe.descent;
  set_color(cr, c);
  cairo_move_to(cr, bx, by);
  cairo_show_text(cr, s.c_str());
}

double text_width(cairo_t* cr, const std::string& s, double size_px) {
  cairo_set_font_size(cr, size_px);
  cairo_text_extents_t te;
  cairo_text_extents(cr, s.c_str(), &te);
  return te.x_advance;
}

// A 1-unit line on pixel centres stays crisp in PNG.
void hline(cairo_t* cr, double x0, double x1, double y, Color c, double width) {
  set_color(cr, c);
  cairo_set_line_width(cr, width);
  cairo_move_to(cr, x0, std::round(y) + 0.5);
  cairo_line_to(cr, x1, std::round(y) + 0.5);
  cairo_stroke(cr);
}
void vline(cairo_t* cr, double x, double y0, double y1, Color c, double width) {
  set_color(cr, c);
  cairo_set_line_width(cr, width);
  cairo_move_to(cr, std::round(x) + 0.5, y0);
  cairo_line_to(cr, std::round(x) + 0.5, y1);
  cairo_stroke(cr);
}

// Typographic minus for negative tick values.
std::string typeset_number(const std::string& s) { return !s.empty() && s[0] == '-' ? "\u2212" + s.substr(1) : s; }

// Liang-Barsky: clips the segment to the rectangle in place; false when nothing of it is inside.
// Keeps far-off points (a value far outside a fixed range) out of cairo's fixed-point range.
bool clip_segment(double& x0, double& y0, double& x1, double& y1, double l, double t, double r, double b) {
  const double dx = x1 - x0, dy = y1 - y0;
  double u0 = 0.0, u1 = 1.0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - l, r - x0, y0 - t, b - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double u = q[i] / p[i];
    if (p[i] < 0.0) {
      u0 = std::max(u0, u);
    } else {
      u1 = std::min(u1, u);
    }
    if (u0 > u1) return false;
  }
  const double nx0 = x0 + u0 * dx, ny0 = y0 + u0 * dy;
  x1 = x0 + u1 * dx;
  y1 = y0 + u1 * dy;
  x0 = nx0;
  y0 = ny0;
  return true;
}

void draw_series(cairo_t* cr, const Series& s, const PanelLayout& l) {
  const double margin = s.line_width_px + 2.0;  // clip a little outside so line ends stay round
  const double cl = l.left - margin, ct = l.top - margin, cr_ = l.right + margin, cb = l.bottom + margin;
  const std::size_t n = std::min(s.x.size(), s.y.size());
  const auto point = [&](std::size_t i, double& px, double& py) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) return false;
    px = l.to_x(s.x[i]);
    py = l.to_y(s.y[i]);
    return std::isfinite(px) && std::isfinite(py);
  };
  set_color(cr, s.color);
  cairo_set_line_width(cr, s.line_width_px);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  bool open = false;  // the path's current point is the previous sample
  double ppx = 0, ppy = 0;
  bool prev = false;
  for (std::size_t i = 0; i < n; ++i) {
    double px = 0, py = 0;
    if (!point(i, px, py)) {
      prev = open = false;
      continue;
    }
    if (prev) {
      // Dense series (500 Hz truth over a minute) would put thousands of points on each pixel
      // column of a vector file: skip a point within kSimplifyPx of the last one drawn unless it
      // ends a run, so the line is off by less than that.
      double qx = 0, qy = 0;
      const bool ends_run = i + 1 >= n || !point(i + 1, qx, qy);
      if (!ends_run && std::hypot(px - ppx, py - ppy) < kSimplifyPx) continue;
      double x0 = ppx, y0 = ppy, x1 = px, y1 = py;
      if (clip_segment(x0, y0, x1, y1, cl, ct, cr_, cb)) {
        if (!open || x0 != ppx || y0 != ppy) cairo_move_to(cr, x0, y0);
        cairo_line_to(cr, x1, y1);
        open = x1 == px && y1 == py;
      } else {
        open = false;
      }
    } else {
      double qx = 0, qy = 0;
      const bool next = i + 1 < n && point(i + 1, qx, qy);
      if (!next && px >= l.left && px <= l.right && py >= l.top && py <= l.bottom) {
        // An isolated sample between gaps: a dot, or it would not show at all.
        cairo_stroke(cr);
        cairo_arc(cr, px, py, s.line_width_px, 0, 2 * std::numbers::pi);
        cairo_fill(cr);
      }
    }
    ppx = px;
    ppy = py;
    prev = true;
  }
  cairo_stroke(cr);
}

// One row above the data area, right-aligned, so it never hides data; returns its left edge.
double draw_legend(cairo_t* cr, const Panel& p, const PanelLayout& l) {
  constexpr double kSamplePx = 22.0, kGapPx = 6.0, kEntryGapPx = 16.0;
  double width = 0.0;
  for (const Series& s : p.series)
    if (!s.label.empty()) width += (width > 0 ? kEntryGapPx : 0.0) + kSamplePx + kGapPx + text_width(cr, s.label, kLegendFontPx);
  if (width == 0.0) return l.right;
  const double left = std::max(4.0, l.right - width);
  const double cy = l.top - kPanelTitlePx / 2.0;
  double x = left;
  for (const Series& s : p.series) {
    if (s.label.empty()) continue;
    set_color(cr, s.color);
    cairo_set_line_width(cr, std::max(2.0, s.line_width_px));
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    cairo_move_to(cr, x, std::round(cy) + 0.5);
    cairo_line_to(cr, x + kSamplePx, std::round(cy) + 0.5);
    cairo_stroke(cr);
    x += kSamplePx + kGapPx;
    draw_text(cr, x, cy, s.label, kLegendFontPx, Align::kStart, Align::kCenter);
    x += text_width(cr, s.label, kLegendFontPx) + kEntryGapPx;
  }
  return left;
}

// At least three labelled ticks, so every axis shows its scale.
std::vector<double> axis_ticks(double lo, double hi, int target) {
  std::vector<double> t = nice_ticks(lo, hi, target);
  for (int more = target + 1; t.size() < 3 && more <= 4 * target + 4; ++more) t = nice_ticks(lo, hi, more);
  return t;
}

void draw_panel(cairo_t* cr, const Panel& p, const PanelLayout& l) {
  const std::vector<double> xt = axis_ticks(l.x_min, l.x_max, std::max(3, (l.right - l.left) / 90));
  const std::vector<double> yt = axis_ticks(l.y_min, l.y_max, std::max(3, (l.bottom - l.top) / 45));
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double v : xt) {
    const double x = l.to_x(v);
    vline(cr, x, l.top, l.bottom, kGrid, 1.0);
    vline(cr, x, l.bottom, l.bottom + kTickLengthPx, kInk, 1.0);
    draw_text(cr, std::round(x) + 0.5, l.bottom + kTickLengthPx + 3, typeset_number(tick_label(v, xstep)), kTickFontPx,
              Align::kCenter, Align::kStart);
  }
  for (double v : yt) {
    const double y = l.to_y(v);
    hline(cr, l.left, l.right, y, kGrid, 1.0);
    hline(cr, l.left - kTickLengthPx, l.left, y, kInk, 1.0);
    draw_text(cr, l.left - kTickLengthPx - 4, std::round(y) + 0.5, typeset_number(tick_label(v, ystep)), kTickFontPx,
              Align::kEnd, Align::kCenter);
  }
  if (l.y_min < 0 && l.y_max > 0) hline(cr, l.left, l.right, l.to_y(0.0), kGray, 1.0);

  cairo_save(cr);
  cairo_rectangle(cr, l.left, l.top, l.right - l.left + 1, l.bottom - l.top + 1);
  cairo_clip(cr);
  for (const Series& s : p.series) draw_series(cr, s, l);
  cairo_restore(cr);

  set_color(cr, kInk);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, l.left + 0.5, l.top + 0.5, l.right - l.left, l.bottom - l.top);
  cairo_stroke(cr);

  // The panel title is centred, or left-aligned when the legend needs the space.
  const double legend_left = draw_legend(cr, p, l);
  const double centre = (l.left + l.right) / 2.0;
  const bool centred = centre + text_width(cr, p.title, kLabelFontPx) / 2 + 10 < legend_left;
  draw_text(cr, centred ? centre : l.left, l.top - kPanelTitlePx / 2.0, p.title, kLabelFontPx,
            centred ? Align::kCenter : Align::kStart, Align::kCenter);
  draw_text(cr, (l.left + l.right) / 2.0, l.bottom + kBottomPx - 2, p.x_label, kLabelFontPx, Align::kCenter, Align::kEnd);
  if (!p.y_label.empty()) {
    cairo_save(cr);
    cairo_translate(cr, 6, (l.top + l.bottom) / 2.0);
    cairo_rotate(cr, -std::numbers::pi / 2);
    draw_text(cr, 0, 0, p.y_label, kLabelFontPx, Align::kCenter, Align::kStart);
    cairo_restore(cr);
  }
}

void draw_figure(cairo_t* cr, const Figure& fig, const FigureLayout& layout) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  draw_text(cr, layout.width_px / 2.0, layout.title_bottom_px / 2.0, fig.title, kTitleFontPx, Align::kCenter,
            Align::kCenter);
  for (std::size_t i = 0; i < fig.panels.size(); ++i) draw_panel(cr, fig.panels[i], layout.panels[i]);
}

struct FileSink {
  std::FILE* f = nullptr;
  int error = 0;  // errno of the first failed write
};

cairo_status_t write_to_file(void* closure, const unsigned char* data, unsigned int length) {
  auto* sink = static_cast<FileSink*>(closure);
  if (std::fwrite(data, 1, length, sink->f) != length) {
    if (sink->error == 0) sink->error = errno != 0 ? errno : EIO;
    return CAIRO_STATUS_WRITE_ERROR;
  }
  return CAIRO_STATUS_SUCCESS;
}

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

// Renders into an open file; "" on success, else the reason.
std::string render(Format format, const Figure& fig, FileSink& sink) {
  const FigureLayout layout = layout_figure(fig);
  const double w = layout.width_px, h = layout.height_px;
  SurfacePtr surface(format == Format::kPng   ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, layout.width_px, layout.height_px)
                     : format == Format::kSvg ? cairo_svg_surface_create_for_stream(write_to_file, &sink, w, h)
                                              : cairo_pdf_surface_create_for_stream(write_to_file, &sink, w, h),
                     &cairo_surface_destroy);
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) return cairo_status_to_string(cairo_surface_status(surface.get()));
  if (format == Format::kPdf && !fig.title.empty()) {
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_TITLE, fig.title.c_str());
  }
  {
    ContextPtr cr(cairo_create(surface.get()), &cairo_destroy);
    draw_figure(cr.get(), fig, layout);
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS) return cairo_status_to_string(cairo_status(cr.get()));
  }
  cairo_status_t st = CAIRO_STATUS_SUCCESS;
  if (format == Format::kPng) {
    st = cairo_surface_write_to_png_stream(surface.get(), write_to_file, &sink);
  } else {
    cairo_surface_finish(surface.get());  // vector surfaces write their document here
    st = cairo_surface_status(surface.get());
  }
  if (sink.error != 0) return std::strerror(sink.error);
  return st == CAIRO_STATUS_SUCCESS ? "" : cairo_status_to_string(st);
}

}  // namespace

FigureLayout layout_figure(const Figure& fig) {
  FigureLayout out;
  out.width_px = std::max(fig.width_px, kMinWidthPx);
  const int panel_h = std::max(fig.panel_height_px, kMinPanelHeightPx);
  out.title_bottom_px = fig.title.empty() ? 0 : kTitleBandPx;
  int y = fig.title.empty() ? kTopPadPx : kTitleBandPx;
  for (const Panel& p : fig.panels) {
    PanelLayout l;
    l.left = kLeftPx;
    l.right = out.width_px - kRightPx;
    l.top = y + kPanelTitlePx;
    l.bottom = y + panel_h - kBottomPx;
    data_range(p, true, l.x_min, l.x_max);
    data_range(p, false, l.y_min, l.y_max);
    out.panels.push_back(l);
    y += panel_h;
  }
  out.height_px = y + kTopPadPx;
  return out;
}

std::optional<Format> format_from_path(const std::string& path) {
  const auto dot = path.find_last_of("./");
  if (dot == std::string::npos || path[dot] != '.') return std::nullopt;
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "png") return Format::kPng;
  if (ext == "svg") return Format::kSvg;
  if (ext == "pdf") return Format::kPdf;
  return std::nullopt;
}

std::string check_plot_path(const std::string& path) {
  if (format_from_path(path)) return "";
  return "unsupported plot format '" + path + "': the file name must end in .png, .svg or .pdf";
}

bool write_figure(const std::string& path, const Figure& fig, std::string& error) {
  const std::optional<Format> format = format_from_path(path);
  if (!format) {
    error = check_plot_path(path);
    return false;
  }
  FileSink sink;
  sink.f = std::fopen(path.c_str(), "wb");
  if (sink.f == nullptr) {
    error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  std::string why = render(*format, fig, sink);
  if (std::fclose(sink.f) != 0 && why.empty()) why = std::strerror(errno);
  if (!why.empty()) {
    std::remove(path.c_str());  // no truncated figure left behind
    error = "cannot write " + path + ": " + why;
    return false;
  }
  return true;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || !std::isfinite(hi - lo) || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int k = 0; k < 100; ++k) {
    const double v = first + k * step;  // not a running sum: no drift in long axes
    if (v > hi + step * 1e-9) break;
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

}  // namespace edgeflight::plot
