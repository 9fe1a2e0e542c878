#include "edgeflight/edgeflow/matching.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "edgeflight/edgeflow/line_fit.hpp"
#include "edgeflight/edgeflow/refine.hpp"

namespace edgeflight::edgeflow {
namespace {

// A smooth, non-periodic "histogram" evaluated at a (possibly fractional) position.
double signal(double x) {
  return 1000.0 + 400.0 * std::sin(0.31 * x) + 250.0 * std::sin(0.77 * x + 1.0) + 120.0 * std::cos(1.9 * x);
}

std::vector<HistValue> sampled(int n, double shift) {
  std::vector<HistValue> h(static_cast<std::size_t>(n));
  for (int x = 0; x < n; ++x) h[static_cast<std::size_t>(x)] = static_cast<HistValue>(std::lround(signal(x - shift)));
  return h;
}

struct Out {
  std::vector<float> disp;
  std::vector<std::uint8_t> valid;
  std::vector<float> contrast;
  int count = 0;
};

Out match(const std::vector<HistValue>& prev, const std::vector<HistValue>& cur, MatchParams p) {
  Out o;
  const int n = static_cast<int>(prev.size());
  o.disp.assign(static_cast<std::size_t>(n), -99.f);
  o.valid.assign(static_cast<std::size_t>(n), 7);
  o.contrast.assign(static_cast<std::size_t>(n), -1.f);
  o.count = match_local(prev.data(), cur.data(), n, p, o.disp.data(), o.valid.data(), o.contrast.data());
  return o;
}

TEST(Matching, PositiveDisplacementMeansContentMovedTowardPlusX) {
  MatchParams p;
  p.subpixel = false;
  const Out o = match(sampled(128, 0.0), sampled(128, 3.0), p);  // cur[x] = prev[x - 3]
  ASSERT_GT(o.count, 0);
  for (int x = 0; x < 128; ++x) {
    if (o.valid[static_cast<std::size_t>(x)] != 0) {
      EXPECT_FLOAT_EQ(o.disp[static_cast<std::size_t>(x)], 3.f) << x;
    }
  }
  const Out back = match(sampled(128, 0.0), sampled(128, -4.0), p);
  for (int x = 0; x < 128; ++x) {
    if (back.valid[static_cast<std::size_t>(x)] != 0) {
      EXPECT_FLOAT_EQ(back.disp[static_cast<std::size_t>(x)], -4.f);
    }
  }
}

TEST(Matching, ValidOnlyWhereWindowAndSearchFit) {
  MatchParams p;  // W = 9, D = 10
  const int n = 60;
  Out o = match(sampled(n, 0), sampled(n, 1), p);
  for (int x = 0; x < n; ++x) {
    const bool expect = x - 9 - 10 >= 0 && x + 9 + 10 <= n - 1;
    EXPECT_EQ(o.valid[static_cast<std::size_t>(x)] != 0, expect) << x;
    if (!expect) {
      EXPECT_EQ(o.disp[static_cast<std::size_t>(x)], 0.f);
      EXPECT_EQ(o.contrast[static_cast<std::size_t>(x)], 0.f);
    }
  }
  EXPECT_EQ(o.count, n - 2 * 19);
  // The search centre moves the valid range: x + c - D - W >= 0 and x + c + D + W <= n - 1.
  p.centre = 5;
  o = match(sampled(n, 0), sampled(n, 5), p);
  for (int x = 0; x < n; ++x) {
    const bool expect = x >= 9 && x <= n - 1 - 9 && x + 5 - 19 >= 0 && x + 5 + 19 <= n - 1;
    EXPECT_EQ(o.valid[static_cast<std::size_t>(x)] != 0, expect) << x;
  }
  // Too short: nothing valid, no crash.
  EXPECT_EQ(match(sampled(30, 0), sampled(30, 0), MatchParams{}).count, 0);
}

TEST(Matching, TiesGoToTheSmallestShift) {
  MatchParams p;
  p.subpixel = false;
  const std::vector<HistValue> flat(64, 500);
  const Out o = match(flat, flat, p);
  ASSERT_GT(o.count, 0);
  for (int x = 0; x < 64; ++x) {
    if (o.valid[static_cast<std::size_t>(x)] != 0) {
      EXPECT_EQ(o.disp[static_cast<std::size_t>(x)], 0.f);
      EXPECT_EQ(o.contrast[static_cast<std::size_t>(x)], 0.f);  // flat cost: no contrast
    }
  }
  // Period-4 pattern: shifts 0, +-4, +-8 all match exactly -> 0 wins.
  std::vector<HistValue> periodic(80);
  for (int x = 0; x < 80; ++x) periodic[static_cast<std::size_t>(x)] = (x % 4 == 0) ? 900 : 100;
  const Out q = match(periodic, periodic, p);
  for (int x = 0; x < 80; ++x) {
    if (q.valid[static_cast<std::size_t>(x)] != 0) {
      EXPECT_EQ(q.disp[static_cast<std::size_t>(x)], 0.f);
    }
  }
  // Period 4 shifted by 2: +2 and -2 tie; the rule picks the negative one (documented).
  std::vector<HistValue> shifted(80);
  for (int x = 0; x < 80; ++x) shifted[static_cast<std::size_t>(x)] = ((x + 2) % 4 == 0) ? 900 : 100;
  const Out r = match(periodic, shifted, p);
  for (int x = 0; x < 80; ++x) {
    if (r.valid[static_cast<std::size_t>(x)] != 0) {
      EXPECT_EQ(std::abs(r.disp[static_cast<std::size_t>(x)]), 2.f);
    }
  }
}

TEST(Matching, SubpixelInterpolation) {
  // Parabola through (-1, 4), (0, 1), (1, 2): vertex at (4 - 2) / (2 * (4 - 2 + 2)) = 0.25.
  EXPECT_NEAR(subpixel_offset(4, 1, 2, SubpixelMethod::kParabola), 0.25f, 1e-6f);
  // Exact V with minimum at +0.3 (slope 10): costs 13, 3, 7.
  EXPECT_NEAR(subpixel_offset(13, 3, 7, SubpixelMethod::kEquiangular), 0.3f, 1e-6f);
  EXPECT_EQ(subpixel_offset(5, 5, 5, SubpixelMethod::kParabola), 0.f);
  EXPECT_LE(std::abs(subpixel_offset(100, 0, 0, SubpixelMethod::kParabola)), 0.5f);
  // On a sampled signal shifted by 2.4 px, every valid sub-pixel estimate is within half a pixel.
  const Out o = match(sampled(128, 0.0), sampled(128, 2.4), MatchParams{});
  for (int x = 0; x < 128; ++x) {
    if (o.valid[static_cast<std::size_t>(x)] != 0) {
      EXPECT_NEAR(o.disp[static_cast<std::size_t>(x)], 2.4, 0.5) << x;
    }
  }
}

TEST(Matching, SearchCentreFindsShiftsBeyondTheSearchRange) {
  MatchParams p;  // D = 10
  p.subpixel = false;
  const auto prev = sampled(160, 0.0);
  const auto cur = sampled(160, 14.0);
  Out o = match(prev, cur, p);
  int wrong = 0;
  for (int x = 0; x < 160; ++x) wrong += o.valid[static_cast<std::size_t>(x)] != 0 && o.disp[static_cast<std::size_t>(x)] != 14.f;
  EXPECT_GT(wrong, 0);  // 14 is outside +-10 around 0
  p.centre = 13;        // e.g. the rotation shift over the horizon
  o = match(prev, cur, p);
  ASSERT_GT(o.count, 10);
  for (int x = 0; x < 160; ++x) {
    if (o.valid[static_cast<std::size_t>(x)] != 0) {
      EXPECT_EQ(o.disp[static_cast<std::size_t>(x)], 14.f) << x;
    }
  }
}

// The formula written out directly, for comparison with the optimised paths (the AVX2
// kernel serves D <= 11, the generic loop D > 11 and CPUs without AVX2).
void reference_match(const std::vector<HistValue>& prev, const std::vector<HistValue>& cur, const MatchParams& p,
                     std::vector<float>& disp, std::vector<std::uint8_t>& valid) {
  const int n = static_cast<int>(prev.size());
  const int w = p.half_window, d = p.search, c = p.centre;
  disp.assign(static_cast<std::size_t>(n), 0.f);
  valid.assign(static_cast<std::size_t>(n), 0);
  for (int x = 0; x < n; ++x) {
    if (x - w < 0 || x + w > n - 1 || x + c - d - w < 0 || x + c + d + w > n - 1) continue;
    std::vector<long> cost;
    for (int s = -d; s <= d; ++s) {
      long sum = 0;
      for (int k = -w; k <= w; ++k) {
        sum += std::abs(prev[static_cast<std::size_t>(x + k)] - cur[static_cast<std::size_t>(x + c + s + k)]);
      }
      cost.push_back(sum);
    }
    int best = d;
    for (int m = 0; m <= d; ++m) {  // smallest |s| first, -s before +s, strict improvement
      for (const int j : {d - m, d + m}) {
        if (cost[static_cast<std::size_t>(j)] < cost[static_cast<std::size_t>(best)]) best = j;
      }
    }
    float v = static_cast<float>(c + best - d);
    if (p.subpixel && best > 0 && best < 2 * d) {
      v += subpixel_offset(cost[static_cast<std::size_t>(best - 1)], cost[static_cast<std::size_t>(best)],
                           cost[static_cast<std::size_t>(best + 1)], p.method);
    }
    disp[static_cast<std::size_t>(x)] = v;
    valid[static_cast<std::size_t>(x)] = 1;
  }
}

TEST(Matching, OptimisedPathsEqualTheFormula) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> val(0, 30000);
  for (const int d : {1, 5, 10, 11, 12, 20, 32}) {
    for (const int centre : {0, 3, -7}) {
      for (const int w : {1, 9, 15}) {
        std::vector<HistValue> prev(150), cur(150);
        for (auto& v : prev) v = val(rng);
        for (std::size_t i = 0; i < cur.size(); ++i) cur[i] = (i >= 4 ? prev[i - 4] : 0) + val(rng) / 20;
        MatchParams p;
        p.search = d;
        p.centre = centre;
        p.half_window = w;
        std::vector<float> rd;
        std::vector<std::uint8_t> rv;
        reference_match(prev, cur, p, rd, rv);
        const Out o = match(prev, cur, p);
        ASSERT_EQ(o.valid, rv) << "d=" << d << " c=" << centre << " w=" << w;
        for (std::size_t i = 0; i < rd.size(); ++i) {
          ASSERT_NEAR(o.disp[i], rd[i], 1e-5) << "d=" << d << " c=" << centre << " w=" << w << " x=" << i;
        }
      }
    }
  }
}

// The `efctl flow --histograms` use: two raw histograms, displacement per position, line fit.
TEST(Matching, RawShiftedHistogramGivesFlowAtCentre) {
  const auto prev = sampled(128, 0.0);
  const auto cur = sampled(128, 1.6);
  Out o = match(prev, cur, MatchParams{});
  const LineFit fit = fit_line(o.disp.data(), o.valid.data(), 128);
  ASSERT_TRUE(fit.valid);
  EXPECT_NEAR(fit.centre_value, 1.6, 0.15);
  EXPECT_NEAR(fit.slope, 0.0, 0.01);
  const LineFit refined = refine_line(prev.data(), cur.data(), 128, o.valid.data(), fit, 2);
  EXPECT_NEAR(refined.centre_value, 1.6, 0.02);
}

}  // namespace
}  // namespace edgeflight::edgeflow
