#include "edgeflight/edgeflow/line_fit.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "edgeflight/edgeflow/horizon.hpp"

namespace edgeflight::edgeflow {
namespace {

TEST(LineFit, RecoversSlopeAndCentreValueNotIntercept) {
  const int n = 101;  // centre at x = 50
  std::vector<float> v(n);
  std::vector<std::uint8_t> valid(n, 0);
  for (int x = 20; x < 90; ++x) {
    v[static_cast<std::size_t>(x)] = static_cast<float>(0.02 * x + 1.5);
    valid[static_cast<std::size_t>(x)] = 1;
  }
  v[5] = 1e6f;  // garbage where invalid must not matter
  const LineFit f = fit_line(v.data(), valid.data(), n);
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.count, 70);
  EXPECT_NEAR(f.slope, 0.02, 1e-6);
  EXPECT_NEAR(f.intercept, 1.5, 1e-5);
  EXPECT_NEAR(f.centre_value, 1.5 + 0.02 * 50, 1e-5);
  EXPECT_NEAR(f.rms_residual, 0.0, 1e-4);
}

TEST(LineFit, EvenLengthCentreIsHalfIntegerAndTooFewPointsInvalid) {
  std::vector<float> v = {0, 1, 2, 3};
  std::vector<std::uint8_t> valid = {1, 1, 1, 1};
  const LineFit f = fit_line(v.data(), valid.data(), 4);
  EXPECT_NEAR(f.centre_value, 1.5, 1e-9);  // (length - 1) / 2
  valid = {0, 1, 0, 0};
  EXPECT_FALSE(fit_line(v.data(), valid.data(), 4).valid);
  valid = {0, 0, 0, 0};
  EXPECT_FALSE(fit_line(v.data(), valid.data(), 4).valid);
}

TEST(LineFit, TrimmingDropsAnOutlier) {
  const int n = 64;
  std::vector<float> v(n);
  std::vector<std::uint8_t> valid(n, 1);
  for (int x = 0; x < n; ++x) v[static_cast<std::size_t>(x)] = 2.0f + ((x % 2) != 0 ? 0.05f : -0.05f);
  v[40] = 9.0f;  // a false match
  const LineFit plain = fit_line(v.data(), valid.data(), n);
  const LineFit trimmed = fit_line_trimmed(v.data(), valid.data(), n);
  EXPECT_GT(std::abs(plain.centre_value - 2.0), 0.05);
  EXPECT_NEAR(trimmed.centre_value, 2.0, 0.01);
  EXPECT_EQ(valid[40], 0);
  EXPECT_EQ(trimmed.count, n - 1);
}

TEST(Horizon, PaperRuleOwnAxis) {
  HorizonInput in;
  in.horizon_max = 10;
  in.available = 10;
  in.own_valid = true;
  in.other_valid = true;
  in.other_flow_px = 0.f;
  in.other_extent_px = 96;
  in.own_flow_px = 0.05f;
  EXPECT_EQ(choose_horizon(in), 10);  // min(ceil(20), 10)
  in.own_flow_px = -0.3f;
  EXPECT_EQ(choose_horizon(in), 4);  // ceil(3.33)
  in.own_flow_px = 0.25f;
  EXPECT_EQ(choose_horizon(in), 4);
  in.own_flow_px = 2.0f;
  EXPECT_EQ(choose_horizon(in), 1);
  in.own_flow_px = 0.01f;
  in.available = 3;  // ring not full yet
  EXPECT_EQ(choose_horizon(in), 3);
  in.own_valid = false;  // no previous estimate: the safe choice
  EXPECT_EQ(choose_horizon(in), 1);
}

TEST(Horizon, FastOtherAxisShortensTheHorizon) {
  HorizonInput in;
  in.horizon_max = 10;
  in.available = 10;
  in.own_valid = true;
  in.own_flow_px = 0.05f;  // alone: n = 10
  in.other_valid = true;
  in.other_extent_px = 96;
  in.cross_axis_fraction = 0.05f;  // budget 4.8 px of other-axis motion
  in.other_flow_px = 1.0f;
  EXPECT_EQ(choose_horizon(in), 4);
  in.other_flow_px = -2.0f;
  EXPECT_EQ(choose_horizon(in), 2);
  in.other_flow_px = 8.0f;
  EXPECT_EQ(choose_horizon(in), 1);
  in.other_flow_px = 0.3f;  // 10 frames * 0.3 = 3 px < 4.8: no limit
  EXPECT_EQ(choose_horizon(in), 10);
  in.other_valid = false;  // unknown other axis: paper rule only
  in.other_flow_px = 8.0f;
  EXPECT_EQ(choose_horizon(in), 10);
}

// cross_axis_fraction = 0: the paper's own-axis rule alone, whatever the other axis does.
TEST(Horizon, ZeroCrossAxisFractionIsThePaperRule) {
  HorizonInput in;
  in.horizon_max = 10;
  in.available = 10;
  in.own_valid = true;
  in.own_flow_px = 0.3f;  // ceil(1 / 0.3) = 4
  in.other_valid = true;
  in.other_extent_px = 96;
  in.other_flow_px = 8.0f;  // with the limit at 0.05: n = 1
  in.cross_axis_fraction = 0.f;
  EXPECT_EQ(choose_horizon(in), 4);
  in.own_flow_px = 0.05f;
  EXPECT_EQ(choose_horizon(in), 10);
}

}  // namespace
}  // namespace edgeflight::edgeflow
