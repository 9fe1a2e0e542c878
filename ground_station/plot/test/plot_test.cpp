#include "edgeflight/plot/plot.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

using namespace edgeflight::plot;
using edgeflight::dataset::RgbImage;

namespace {
Color at(const RgbImage& img, int x, int y) {
  const std::uint8_t* p = img.pixels.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x)) * 3;
  return {p[0], p[1], p[2]};
}
int count_color(const RgbImage& img, Color c, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) n += at(img, x, y) == c;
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
  EXPECT_EQ(tick_label(0.25, 0.05), "0.25");
  EXPECT_EQ(tick_label(20.0, 10.0), "20");
}

TEST(Plot, SeriesPixelsWhereExpected) {
  Figure fig;
  fig.title = "Test figure";
  fig.width_px = 400;
  fig.panel_height_px = 200;
  Panel p;
  p.x_min = 0;
  p.x_max = 10;
  p.y_min = -1;
  p.y_max = 1;
  p.y_label = "v [m/s]";
  // Horizontal red line at y = 0.5 over x in [2, 8]; blue vertical step at x = 5 in panel 2.
  p.series.push_back({"red", {2, 8}, {0.5, 0.5}, kRed, 1});
  p.series.push_back({"", {NAN, 1.0}, {0.0, NAN}, kGreen, 1});  // nothing finite: nothing drawn
  fig.panels.push_back(p);
  Panel q = p;
  q.series = {{"blue", {5, 5}, {-0.8, 0.2}, kBlue, 3}};
  fig.panels.push_back(q);

  std::vector<PanelLayout> l;
  const RgbImage img = render_figure(fig, &l);
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(img.height, 22 + 2 * 200 + 4);
  const int ry = static_cast<int>(std::lround(l[0].to_px_y(0.5)));
  const int rx0 = static_cast<int>(std::lround(l[0].to_px_x(2))), rx1 = static_cast<int>(std::lround(l[0].to_px_x(8)));
  // Legend sits at the top right; check the part of the line left of it.
  for (int x = rx0; x <= rx0 + 40; ++x) EXPECT_EQ(at(img, x, ry), kRed) << x;
  EXPECT_NE(at(img, rx0 - 3, ry), kRed);
  EXPECT_NE(at(img, rx1 + 3, ry), kRed);
  EXPECT_EQ(count_color(img, kRed, 0, ry + 2, img.width - 1, l[0].bottom), 0);  // nothing red below
  EXPECT_EQ(count_color(img, kGreen, 0, 0, img.width - 1, img.height - 1), 0);
  // Thick blue vertical segment in panel 2.
  const int bx = static_cast<int>(std::lround(l[1].to_px_x(5)));
  const int by0 = static_cast<int>(std::lround(l[1].to_px_y(-0.8))), by1 = static_cast<int>(std::lround(l[1].to_px_y(0.2)));
  for (int y = by1; y <= by0; ++y) {
    EXPECT_EQ(at(img, bx - 1, y), kBlue);
    EXPECT_EQ(at(img, bx + 1, y), kBlue);
  }
  EXPECT_EQ(count_color(img, kBlue, 0, 0, img.width - 1, l[0].bottom), 0);  // none in panel 1
  // Tick labels are drawn in black left of the axis.
  EXPECT_GT(count_color(img, kBlack, 0, l[0].top, l[0].left - 6, l[0].bottom), 20);
}

TEST(Plot, AutoRangeAndPng) {
  Figure fig;
  Panel p;
  std::vector<double> x, y;
  for (int i = 0; i < 100; ++i) {
    x.push_back(i * 0.1);
    y.push_back(std::sin(i * 0.1));
  }
  p.series.push_back({"sin", x, y, kOrange, 2});
  p.series.push_back({"huge", {0, 1}, {1e300, -1e300}, kPurple, 1});  // must not hang or crash
  fig.panels.push_back(p);
  const auto l = layout_figure(fig);
  EXPECT_LE(l[0].x_min, 0.0);
  EXPECT_GE(l[0].x_max, 9.9);
  const std::string path = (std::filesystem::temp_directory_path() / "ef_plot_test.png").string();
  std::string err;
  ASSERT_TRUE(write_figure_png(path, fig, err)) << err;
  // Independent check of the file with libpng.
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_read_info(png, info);
  EXPECT_EQ(png_get_image_width(png, info), 1000u);
  EXPECT_EQ(png_get_image_height(png, info), static_cast<png_uint_32>(4 + 260 + 4));
  EXPECT_EQ(png_get_color_type(png, info), PNG_COLOR_TYPE_RGB);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
}
