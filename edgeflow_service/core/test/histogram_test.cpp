#include "edgeflight/edgeflow/histogram.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <vector>

namespace edgeflight::edgeflow {
namespace {

// Straightforward definitions from the issue, independent of the optimised code.
void reference(const std::vector<std::uint8_t>& img, int w, int h, int stride, GradientKind kind,
               std::vector<HistValue>& hx, std::vector<HistValue>& hy) {
  hx.assign(static_cast<std::size_t>(w), 0);
  hy.assign(static_cast<std::size_t>(h), 0);
  const auto I = [&](int x, int y) { return static_cast<int>(img[static_cast<std::size_t>(y * stride + x)]); };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (kind == GradientKind::kCentralDifference) {
        if (x >= 1 && x <= w - 2) hx[x] += std::abs(I(x + 1, y) - I(x - 1, y));
        if (y >= 1 && y <= h - 2) hy[y] += std::abs(I(x, y + 1) - I(x, y - 1));
      } else if (x >= 1 && x <= w - 2 && y >= 1 && y <= h - 2) {
        const int gx = (I(x + 1, y - 1) + 2 * I(x + 1, y) + I(x + 1, y + 1)) -
                       (I(x - 1, y - 1) + 2 * I(x - 1, y) + I(x - 1, y + 1));
        const int gy = (I(x - 1, y + 1) + 2 * I(x, y + 1) + I(x + 1, y + 1)) -
                       (I(x - 1, y - 1) + 2 * I(x, y - 1) + I(x + 1, y - 1));
        hx[x] += std::abs(gx);
        hy[y] += std::abs(gy);
      }
    }
  }
}

TEST(Histogram, HandMadeCentralDifference) {
  // 4 x 3 image, stride 4.
  const std::vector<std::uint8_t> img = {
      0, 10, 20, 30,  //
      5, 5, 5, 5,     //
      9, 0, 9, 0,     //
  };
  std::vector<HistValue> hx(4), hy(3);
  edge_histograms(ImageView{img.data(), 4, 3, 4}, GradientKind::kCentralDifference, hx.data(), hy.data());
  // hist_x[1] = |20-0| + |5-5| + |9-9| = 20; hist_x[2] = |30-10| + 0 + |0-0| = 20.
  EXPECT_EQ(hx[0], 0);
  EXPECT_EQ(hx[1], 20);
  EXPECT_EQ(hx[2], 20);
  EXPECT_EQ(hx[3], 0);
  // hist_y[1] = |9-0| + |0-10| + |9-20| + |0-30| = 60.
  EXPECT_EQ(hy[0], 0);
  EXPECT_EQ(hy[1], 60);
  EXPECT_EQ(hy[2], 0);
}

TEST(Histogram, MatchesReferenceForAllWidthsAndKinds) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> px(0, 255);
  for (const GradientKind kind : {GradientKind::kCentralDifference, GradientKind::kSobel}) {
    for (const int w : {3, 5, 17, 18, 33, 34, 35, 64, 65, 127, 128, 200, 640}) {
      for (const int h : {3, 7, 96}) {
        const int stride = w + 5;
        std::vector<std::uint8_t> img(static_cast<std::size_t>(stride * h));
        for (auto& v : img) v = static_cast<std::uint8_t>(px(rng));
        std::vector<HistValue> rx, ry;
        reference(img, w, h, stride, kind, rx, ry);
        std::vector<HistValue> hx(static_cast<std::size_t>(w), -1), hy(static_cast<std::size_t>(h), -1), hx2(hx);
        edge_histograms(ImageView{img.data(), w, h, stride}, kind, hx.data(), hy.data());
        edge_histogram_x(ImageView{img.data(), w, h, stride}, kind, hx2.data());
        EXPECT_EQ(hx, rx) << "w=" << w << " h=" << h;
        EXPECT_EQ(hy, ry) << "w=" << w << " h=" << h;
        EXPECT_EQ(hx2, rx) << "w=" << w << " h=" << h;
      }
    }
  }
}

TEST(Histogram, StripsAreThePartialSumsOfTheHistograms) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> px(0, 255);
  for (const GradientKind kind : {GradientKind::kCentralDifference, GradientKind::kSobel}) {
    const int w = 40, h = 30, depth = 6;
    std::vector<std::uint8_t> img(static_cast<std::size_t>(w * h));
    for (auto& v : img) v = static_cast<std::uint8_t>(px(rng));
    std::vector<std::uint16_t> top(depth * w), bottom(depth * w), left(depth * h), right(depth * h);
    edge_strips(ImageView{img.data(), w, h, w}, kind, depth, 0, top.data(), bottom.data(), w, left.data(),
                right.data(), h);
    const int r0 = kind == GradientKind::kSobel ? 1 : 0;
    for (int k = 1; k <= depth; ++k) {
      // The first / last k summed rows: the histogram of that sub-image (with one row of context
      // for Sobel) equals the strip.
      std::vector<std::uint8_t> sub_top(img.begin(), img.begin() + (r0 + k + r0) * w);
      std::vector<HistValue> hx, hy;
      reference(sub_top, w, r0 + k + r0, w, kind, hx, hy);
      for (int x = 0; x < w; ++x) EXPECT_EQ(top[static_cast<std::size_t>((k - 1) * w + x)], hx[x]) << k;
      std::vector<std::uint8_t> sub_bottom(img.end() - (r0 + k + r0) * w, img.end());
      reference(sub_bottom, w, r0 + k + r0, w, kind, hx, hy);
      for (int x = 0; x < w; ++x) EXPECT_EQ(bottom[static_cast<std::size_t>((k - 1) * w + x)], hx[x]) << k;
    }
    // Columns: compare left strips with a direct sum of the y gradient.
    std::vector<HistValue> hx, hy;
    for (int k = 1; k <= depth; ++k) {
      for (int y = 1; y < h - 1; ++y) {
        int sum = 0;
        const int c0 = kind == GradientKind::kSobel ? 1 : 0;
        for (int x = c0; x < c0 + k; ++x) {
          const auto I = [&](int xx, int yy) { return static_cast<int>(img[static_cast<std::size_t>(yy * w + xx)]); };
          int g = I(x, y + 1) - I(x, y - 1);
          if (kind == GradientKind::kSobel) {
            g = (I(x - 1, y + 1) + 2 * I(x, y + 1) + I(x + 1, y + 1)) - (I(x - 1, y - 1) + 2 * I(x, y - 1) + I(x + 1, y - 1));
          }
          sum += std::abs(g);
        }
        EXPECT_EQ(left[static_cast<std::size_t>((k - 1) * h + y)], sum) << "k=" << k << " y=" << y;
      }
    }
  }
}

// Band histograms = the literal sums restricted to a row (column) range, for both gradients and
// widths on both sides of the AVX2 block size.
TEST(Histogram, BandsAreTheRestrictedSums) {
  std::mt19937 rng(7);
  for (const GradientKind kind : {GradientKind::kCentralDifference, GradientKind::kSobel}) {
    for (const int w : {20, 34, 65, 128, 131}) {
      const int h = 40;
      std::vector<std::uint8_t> img(static_cast<std::size_t>(w * h));
      for (auto& p : img) p = static_cast<std::uint8_t>(rng() & 0xFF);
      const ImageView v{img.data(), w, h, w};
      const auto I = [&](int x, int y) { return static_cast<int>(img[static_cast<std::size_t>(y * w + x)]); };
      const auto gx = [&](int x, int y) {
        if (kind == GradientKind::kCentralDifference) return std::abs(I(x + 1, y) - I(x - 1, y));
        return std::abs((I(x + 1, y - 1) + 2 * I(x + 1, y) + I(x + 1, y + 1)) -
                        (I(x - 1, y - 1) + 2 * I(x - 1, y) + I(x - 1, y + 1)));
      };
      const auto gy = [&](int x, int y) {
        if (kind == GradientKind::kCentralDifference) return std::abs(I(x, y + 1) - I(x, y - 1));
        return std::abs((I(x - 1, y + 1) + 2 * I(x, y + 1) + I(x + 1, y + 1)) -
                        (I(x - 1, y - 1) + 2 * I(x, y - 1) + I(x + 1, y - 1)));
      };
      const bool sobel = kind == GradientKind::kSobel;
      for (const auto& [b0, b1] : std::vector<std::pair<int, int>>{{0, 5}, {3, 17}, {0, 40}, {30, 40}, {7, 7}}) {
        std::vector<HistValue> bx(static_cast<std::size_t>(w), -1), by(static_cast<std::size_t>(h), -1);
        edge_band_x(v, kind, b0, b1, bx.data());
        for (int x = 0; x < w; ++x) {
          HistValue ref = 0;
          if (x >= 1 && x <= w - 2) {
            for (int y = b0; y < b1; ++y) {
              if (!sobel || (y >= 1 && y <= h - 2)) ref += gx(x, y);
            }
          }
          ASSERT_EQ(bx[static_cast<std::size_t>(x)], ref) << "w=" << w << " x=" << x << " rows " << b0 << ".." << b1;
        }
        const int c0 = std::min(b0, w), c1 = std::min(b1, w);
        edge_band_y(v, kind, c0, c1, by.data());
        for (int y = 0; y < h; ++y) {
          HistValue ref = 0;
          if (y >= 1 && y <= h - 2) {
            for (int x = c0; x < c1; ++x) {
              if (!sobel || (x >= 1 && x <= w - 2)) ref += gy(x, y);
            }
          }
          ASSERT_EQ(by[static_cast<std::size_t>(y)], ref) << "w=" << w << " y=" << y << " cols " << c0 << ".." << c1;
        }
      }
    }
  }
}

}  // namespace
}  // namespace edgeflight::edgeflow
