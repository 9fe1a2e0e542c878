#include "edgeflight/plot/plot.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using namespace edgeflight::plot;
namespace fs = std::filesystem;

namespace {

struct Rgb {
  int width = 0, height = 0;
  std::vector<std::uint8_t> px;  // RGB, row-major
  Color at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
    return {px[i], px[i + 1], px[i + 2]};
  }
};

// Decodes with libpng, independently of the code under test.
bool read_png(const fs::path& path, Rgb& out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(f);
    return false;
  }
  png_init_io(png, f);
  png_read_info(png, info);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_palette_to_rgb(png);
  png_read_update_info(png, info);
  out.width = static_cast<int>(png_get_image_width(png, info));
  out.height = static_cast<int>(png_get_image_height(png, info));
  const bool rgb = png_get_color_type(png, info) == PNG_COLOR_TYPE_RGB;
  out.px.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3, 0);
  std::vector<png_bytep> rows(static_cast<std::size_t>(out.height));
  for (int y = 0; y < out.height; ++y) rows[static_cast<std::size_t>(y)] = out.px.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) * 3;
  if (rgb) png_read_image(png, rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  return rgb;
}

fs::path temp(const std::string& name) { return fs::temp_directory_path() / ("ef_plot_test_" + name); }

Rgb render_png(const Figure& fig, const std::string& name) {
  const fs::path path = temp(name);
  std::string err;
  EXPECT_TRUE(write_figure(path.string(), fig, err)) << err;
  Rgb img;
  EXPECT_TRUE(read_png(path, img)) << path;
  return img;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// How far a pixel is along the blend from white (0) to `c` (1), or -1 when it is no such blend
// (another colour, e.g. grid grey or another series).
double blend_toward(Color px, Color c) {
  const double a = (255.0 - px.g) / (255.0 - c.g);
  if (a < -0.02 || a > 1.02) return -1;
  const double er = std::abs(255.0 - a * (255.0 - c.r) - px.r), eb = std::abs(255.0 - a * (255.0 - c.b) - px.b);
  return er <= 10 && eb <= 10 ? std::clamp(a, 0.0, 1.0) : -1;
}

bool near(Color a, Color b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

int luminance(Color c) { return (c.r * 299 + c.g * 587 + c.b * 114) / 1000; }

Figure one_panel(const std::string& title) {
  Figure fig;
  fig.title = title;
  fig.width_px = 500;
  fig.panel_height_px = 320;
  Panel& p = fig.panels.emplace_back();
  p.x_min = 0;
  p.x_max = 10;
  p.y_min = 0;
  p.y_max = 10;
  p.x_label = "time [s]";
  p.y_label = "v_x [m/s]";
  return fig;
}

// Minimal XML well-formedness: every element closed in order, one root, no stray '<'.
bool well_formed_xml(const std::string& s, std::string& why) {
  std::vector<std::string> open;
  std::size_t i = 0;
  int roots = 0;
  while ((i = s.find('<', i)) != std::string::npos) {
    if (s.compare(i, 4, "<!--") == 0) {
      i = s.find("-->", i);
      if (i == std::string::npos) return why = "unclosed comment", false;
      continue;
    }
    const std::size_t end = s.find('>', i);
    if (end == std::string::npos) return why = "unclosed tag", false;
    const std::string tag = s.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty() || tag.find('<') != std::string::npos) return why = "bad tag <" + tag + ">", false;
    if (tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      const std::string name = tag.substr(1, tag.find_first_of(" \t\n", 1) - 1);
      if (open.empty() || open.back() != name) return why = "mismatched </" + name + ">", false;
      open.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (open.empty()) ++roots;
    if (tag.back() != '/') open.push_back(name);
  }
  if (!open.empty()) return why = "unclosed <" + open.back() + ">", false;
  if (roots != 1) return why = std::to_string(roots) + " root elements", false;
  return true;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
  return n;
}

}  // namespace

TEST(Plot, NiceTicks) {
  const auto t = nice_ticks(0.0, 1.0, 5);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t[1], 0.2);
  const auto u = nice_ticks(-3.3, 7.1, 5);
  EXPECT_DOUBLE_EQ(u.front(), 0.0);  // step 5: the smallest nice step >= range/target
  EXPECT_DOUBLE_EQ(u.back(), 5.0);
  EXPECT_TRUE(nice_ticks(1.0, 1.0).empty());
  EXPECT_TRUE(nice_ticks(-1e308, 1e308).empty());  // range not representable
  EXPECT_EQ(tick_label(0.25, 0.05), "0.25");
  EXPECT_EQ(tick_label(20.0, 10.0), "20");
}

TEST(Plot, FormatFromFileName) {
  EXPECT_EQ(format_from_path("a/b.png"), Format::kPng);
  EXPECT_EQ(format_from_path("B.SVG"), Format::kSvg);
  EXPECT_EQ(format_from_path("x.y/fig.Pdf"), Format::kPdf);
  EXPECT_EQ(format_from_path("fig.jpg"), std::nullopt);
  EXPECT_EQ(format_from_path("dir.png/fig"), std::nullopt);
  EXPECT_EQ(format_from_path("png"), std::nullopt);
  EXPECT_EQ(check_plot_path("f.svg"), "");
  EXPECT_NE(check_plot_path("f.eps").find(".png, .svg or .pdf"), std::string::npos);
}

TEST(Plot, DiagonalLineIsAntialiasedWhereExpected) {
  Figure fig = one_panel("");
  Series& diag = fig.panels[0].series.emplace_back(Series{"", {}, {}, kRed, 1.5});
  for (int i = 0; i <= 4000; ++i) {  // dense, as a 500 Hz recording: simplified, still on the line
    diag.x.push_back(1 + 8.0 * i / 4000);
    diag.y.push_back(1 + 6.0 * i / 4000);
  }
  const Rgb img = render_png(fig, "diag.png");
  const PanelLayout l = layout_figure(fig).panels[0];
  ASSERT_EQ(img.width, layout_figure(fig).width_px);
  int columns = 0, partial = 0, off_line = 0;
  std::set<int> levels;
  for (int x = static_cast<int>(l.to_x(2)); x <= static_cast<int>(l.to_x(8)); ++x) {
    const double y_expected = l.to_y(1 + (l.x_min + (x + 0.5 - l.left) / (l.right - l.left) * (l.x_max - l.x_min) - 1) * 0.75);
    double ink = 0;
    for (int y = static_cast<int>(y_expected) - 6; y <= static_cast<int>(y_expected) + 6; ++y) {
      const double a = blend_toward(img.at(x, y), kRed);
      if (a < 0) continue;
      ink += a;
      if (a > 0.08 && a < 0.92) {
        ++partial;
        levels.insert(static_cast<int>(std::lround(a * 50)));
      }
    }
    ++columns;
    // The stroke is 1.5 px wide at a slope of about 0.6: about 1.7 px of red per column.
    off_line += ink <= 1.0 || ink >= 3.0;
  }
  ASSERT_GT(columns, 200);
  EXPECT_EQ(off_line, 0);
  // A 1-px aliased line has only full-colour pixels; antialiasing spreads partial coverage over
  // about two pixels per column, at many coverage levels.
  EXPECT_GT(partial, columns * 3 / 2);
  EXPECT_GT(levels.size(), 15u);
}

TEST(Plot, SeriesColoursAndLegend) {
  Figure fig = one_panel("");
  Panel& p = fig.panels[0];
  p.series.push_back({"blue", {0, 10}, {2, 2}, kBlue, 3});
  p.series.push_back({"orange", {0, 10}, {4, 4}, kOrange, 3});
  p.series.push_back({"green", {0, 10}, {6, 6}, kGreen, 3});
  p.series.push_back({"", {NAN, 1.0}, {0.0, NAN}, kPurple, 3});  // nothing finite: nothing drawn
  const Rgb img = render_png(fig, "colours.png");
  const PanelLayout l = layout_figure(fig).panels[0];
  for (const auto& [c, y] : {std::pair{kBlue, 2.0}, {kOrange, 4.0}, {kGreen, 6.0}}) {
    int on_line = 0, elsewhere = 0, legend = 0;
    const int row = static_cast<int>(std::lround(l.to_y(y) - 0.5));
    for (int yy = 0; yy < img.height; ++yy)
      for (int x = 0; x < img.width; ++x) {
        if (!near(img.at(x, yy), c, 6)) continue;
        if (std::abs(yy - row) <= 2) {
          ++on_line;
        } else if (yy < l.top && yy > l.top - 22 && x > l.right - 300) {
          ++legend;  // the legend's line samples, above the data area at the right
        } else {
          ++elsewhere;
        }
      }
    EXPECT_GT(on_line, (l.right - l.left) * 3 / 2) << int(c.r);
    EXPECT_GT(legend, 20) << int(c.r);
    EXPECT_EQ(elsewhere, 0) << int(c.r);
  }
  int purple = 0;
  for (int yy = 0; yy < img.height; ++yy)
    for (int x = 0; x < img.width; ++x) purple += near(img.at(x, yy), kPurple, 20);
  EXPECT_EQ(purple, 0);
}

TEST(Plot, TitleAndLabelsAreAntialiasedText) {
  const Figure titled = one_panel("Velocity: estimate vs truth");
  const FigureLayout lt = layout_figure(titled);
  const Rgb a = render_png(titled, "titled.png");
  ASSERT_GT(lt.title_bottom_px, 0);
  int dark = 0;
  double sum_x = 0;
  std::set<int> greys;
  for (int y = 0; y < lt.title_bottom_px; ++y)
    for (int x = 0; x < a.width; ++x) {
      const Color c = a.at(x, y);
      if (c.r == 255 && c.g == 255 && c.b == 255) continue;
      greys.insert(luminance(c));
      if (luminance(c) < 128) {
        ++dark;
        sum_x += x;
      }
    }
  // Glyph outlines: a few hundred dark pixels and the edges at many grey levels (a bitmap font
  // has one); centred.
  EXPECT_GT(dark, 150);
  EXPECT_GT(greys.size(), 20u);
  EXPECT_NEAR(sum_x / std::max(dark, 1), a.width / 2.0, 25.0);

  // Tick labels left of the y axis, axis label below the x ticks.
  const PanelLayout& l = lt.panels[0];
  int tick_ink = 0, xlabel_ink = 0;
  for (int y = l.top - 8; y <= l.bottom + 8; ++y)
    for (int x = 22; x < l.left - 6; ++x) tick_ink += luminance(a.at(x, y)) < 128;
  for (int y = l.bottom + 22; y < l.bottom + 46; ++y)
    for (int x = l.left; x <= l.right; ++x) xlabel_ink += luminance(a.at(x, y)) < 128;
  EXPECT_GT(tick_ink, 100);
  EXPECT_GT(xlabel_ink, 40);

  // Without a title (and panel title) nothing is drawn above the data area (the top tick label
  // reaches up beside it, left of the axis).
  const Figure untitled = one_panel("");
  const FigureLayout lu = layout_figure(untitled);
  EXPECT_EQ(lu.title_bottom_px, 0);
  const Rgb b = render_png(untitled, "untitled.png");
  int ink = 0;
  for (int y = 0; y < lu.panels[0].top - 1; ++y)
    for (int x = lu.panels[0].left; x < b.width; ++x) ink += !near(b.at(x, y), Color{255, 255, 255}, 0);
  EXPECT_EQ(ink, 0);
}

TEST(Plot, SvgIsXmlWithGlyphsAndPaths) {
  Figure fig = one_panel("Velocity");
  fig.panels[0].series.push_back({"estimate", {0, 5, 10}, {1, 8, 3}, kBlue, 1.5});
  const fs::path with = temp("fig.svg"), without = temp("fig_untitled.svg");
  std::string err;
  ASSERT_TRUE(write_figure(with.string(), fig, err)) << err;
  fig.title.clear();
  ASSERT_TRUE(write_figure(without.string(), fig, err)) << err;
  const std::string s = slurp(with), u = slurp(without);
  std::string why;
  EXPECT_TRUE(well_formed_xml(s, why)) << why;
  EXPECT_EQ(s.rfind("<?xml", 0), 0u);
  EXPECT_NE(s.find("<svg"), std::string::npos);
  EXPECT_GT(count(s, "<path"), 10u);  // series, frame, ticks, glyph outlines
  // Text is drawn as glyph references: the title adds exactly its 8 letters.
  EXPECT_EQ(count(s, "xlink:href=\"#glyph"), count(u, "xlink:href=\"#glyph") + 8) << s.substr(0, 400);
}

TEST(Plot, DenseSeriesStaySmallInVectorFiles) {
  Figure fig = one_panel("");
  Series& s = fig.panels[0].series.emplace_back(Series{"", {}, {}, kBlue, 1.5});
  for (int i = 0; i <= 40000; ++i) {
    s.x.push_back(10.0 * i / 40000);
    s.y.push_back(5 + 4 * std::sin(s.x.back()));
  }
  const fs::path path = temp("dense.svg");
  std::string err;
  ASSERT_TRUE(write_figure(path.string(), fig, err)) << err;
  // 40001 points over ~400 px: every point would be ~20 bytes of path data, 800 kB.
  EXPECT_LT(fs::file_size(path), 120000u);
}

TEST(Plot, PdfDocument) {
  Figure fig = one_panel("Velocity");
  fig.panels[0].series.push_back({"estimate", {0, 10}, {1, 8}, kBlue, 1.5});
  const fs::path path = temp("fig.pdf");
  std::string err;
  ASSERT_TRUE(write_figure(path.string(), fig, err)) << err;
  const std::string s = slurp(path);
  EXPECT_EQ(s.rfind("%PDF-", 0), 0u);
  EXPECT_NE(s.find("/Title (Velocity)"), std::string::npos);  // document metadata
  EXPECT_NE(s.find("%%EOF", s.size() > 64 ? s.size() - 64 : 0), std::string::npos);
}

TEST(Plot, BadPathsAreClearErrors) {
  const Figure fig = one_panel("t");
  std::string err;
  const fs::path jpg = temp("fig.jpg");
  fs::remove(jpg);
  EXPECT_FALSE(write_figure(jpg.string(), fig, err));
  EXPECT_NE(err.find(".png, .svg or .pdf"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(jpg));
  err.clear();
  EXPECT_FALSE(write_figure("/nonexistent-dir/fig.png", fig, err));
  EXPECT_EQ(err, "cannot write /nonexistent-dir/fig.png: No such file or directory");
}

TEST(Plot, AutoRangeAndExtremeValues) {
  Figure fig;
  Panel p;
  std::vector<double> x, y;
  for (int i = 0; i < 100; ++i) {
    x.push_back(i * 0.1);
    y.push_back(std::sin(i * 0.1));
  }
  p.series.push_back({"sin", x, y, kOrange, 2});
  fig.panels.push_back(p);
  p.series.push_back({"huge", {0, 1}, {1e300, -1e300}, kPurple, 1});  // must not hang or crash
  fig.panels.push_back(p);
  const FigureLayout l = layout_figure(fig);
  EXPECT_LE(l.panels[0].x_min, 0.0);
  EXPECT_GE(l.panels[0].x_max, 9.9);
  EXPECT_LT(l.panels[0].y_min, -0.99);
  EXPECT_GT(l.panels[0].y_max, 0.99);
  const Rgb img = render_png(fig, "auto.png");
  EXPECT_EQ(img.width, 1000);
  EXPECT_EQ(img.height, l.height_px);
  for (const char* ext : {"svg", "pdf"}) {
    std::string err;
    EXPECT_TRUE(write_figure(temp(std::string("auto.") + ext).string(), fig, err)) << err;
  }
}
