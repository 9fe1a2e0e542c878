// Unit tests of the offline helpers: metrics, histogram parsing/matching, CSV writer, YAML config.
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <random>
#include <sstream>

#include "edgeflight/edgeflow/matching.hpp"
#include "edgeflight/offline/config_file.hpp"
#include "edgeflight/offline/eval.hpp"
#include "edgeflight/offline/flow_run.hpp"
#include "edgeflight/offline/histograms.hpp"
#include "edgeflight/offline/metrics.hpp"
#include "edgeflight/offline/ablation.hpp"
#include "edgeflight/offline/paper_method.hpp"
#include "edgeflight/offline/protocol.hpp"

using namespace edgeflight::offline;
using edgeflight::edgeflow::HistValue;

TEST(Metrics, MseHandComputed) {
  EXPECT_DOUBLE_EQ(mse({1, 2, 3}, {1, 1, 1}), 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(mse({0.5, -0.5}, {0.0, 0.0}), 0.25);
  EXPECT_TRUE(std::isnan(mse({}, {}))) << "no score for nothing";
  EXPECT_TRUE(std::isnan(nmxm({}, {})));
}

TEST(Metrics, NormalisedMseHandComputed) {
  // MSE 5/3 over mean truth^2 (1 + 1 + 1) / 3 = 1.
  EXPECT_DOUBLE_EQ(normalised_mse({1, 2, 3}, {1, 1, 1}), 5.0 / 3.0);
  // MSE 0.25 over mean truth^2 (4 + 0) / 2 = 2.
  EXPECT_DOUBLE_EQ(normalised_mse({1.5, 0.5}, {2.0, 0.0}), 0.125);
  EXPECT_DOUBLE_EQ(normalised_mse({0, 0}, {1, -3}), 1.0) << "no estimate at all scores 1";
  EXPECT_TRUE(std::isnan(normalised_mse({1, 2}, {0, 0}))) << "no motion: no relative error";
  EXPECT_TRUE(std::isnan(normalised_mse({}, {})));
}

TEST(Metrics, NmxmHandComputed) {
  int lag = 99;
  // est(t) * gt(t + 1): the only overlap product at lag +1 is est[0] * gt[1] = 1.
  EXPECT_DOUBLE_EQ(nmxm({1, 0, 0}, {0, 1, 0}, &lag), 1.0);
  EXPECT_EQ(lag, 1);
  // lag 0: 1*2 + 2*1 = 4; lag -1: est[1]*gt[0] = 4; lag +1: est[0]*gt[1] = 1 -> 4 / sqrt(5 * 5).
  EXPECT_DOUBLE_EQ(nmxm({1, 2}, {2, 1}), 0.8);
  // Magnitude: an inverted estimate correlates perfectly too (no mean removal, |.|).
  EXPECT_DOUBLE_EQ(nmxm({-1, -2, -3}, {1, 2, 3}, &lag), 1.0);
  EXPECT_EQ(lag, 0);
  // No mean removal: constant offset signals correlate.
  EXPECT_NEAR(nmxm({1, 1, 1, 1}, {2, 2, 2, 2}), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(nmxm({0, 0}, {1, 2}), 0.0);
}

TEST(Histograms, ParsesAllSeparatorsAndRejectsJunk) {
  std::vector<HistValue> h;
  std::string err;
  ASSERT_TRUE(parse_histogram_text("1, 2 3\n4\t5,,6 # comment 7\n8\r\n", h, err)) << err;
  EXPECT_EQ(h, (std::vector<HistValue>{1, 2, 3, 4, 5, 6, 8}));
  EXPECT_FALSE(parse_histogram_text("1 2 x3", h, err));
  EXPECT_NE(err.find("value 3 'x3'"), std::string::npos) << err;
  EXPECT_FALSE(parse_histogram_text("1 2.5", h, err));
  EXPECT_NE(err.find("integer"), std::string::npos) << err;
  EXPECT_FALSE(parse_histogram_text("  \n# only a comment\n", h, err));
  EXPECT_EQ(err, "no values");
  EXPECT_FALSE(parse_histogram_text("1e12", h, err));
  EXPECT_NE(err.find("value 1 '1e12'"), std::string::npos) << err;
  EXPECT_NE(err.find("int32 range"), std::string::npos) << err;
}

namespace {
// Smooth random texture: integer sums like a real edge histogram.
std::vector<HistValue> texture(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<double> raw(static_cast<std::size_t>(n + 8));
  for (double& v : raw) v = std::uniform_real_distribution<double>(0, 1000)(rng);
  std::vector<HistValue> h(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    double s = 0;
    for (int k = 0; k < 5; ++k) s += raw[static_cast<std::size_t>(i + k)];
    h[static_cast<std::size_t>(i)] = static_cast<HistValue>(s);
  }
  return h;
}
}  // namespace

TEST(Histograms, KnownShiftGivesDisplacementAndFlow) {
  const int len = 128, shift = 3;
  const std::vector<HistValue> base = texture(len + shift, 7);
  // Content moves toward +x by `shift`: cur[x + shift] = prev[x].
  std::vector<HistValue> prev(base.begin() + shift, base.end());
  std::vector<HistValue> cur(base.begin(), base.begin() + len);
  HistogramMatch m;
  std::string err;
  ASSERT_TRUE(match_histograms(prev, cur, 9, 10, true, m, err)) << err;
  int valid = 0;
  for (int x = 0; x < len; ++x) {
    const bool expect_valid = x - 9 - 10 >= 0 && x + 9 + 10 <= len - 1;
    EXPECT_EQ(m.valid[static_cast<std::size_t>(x)] != 0, expect_valid) << x;
    if (expect_valid) {
      ++valid;
      EXPECT_NEAR(m.displacement[static_cast<std::size_t>(x)], shift, 0.5) << x;
    }
  }
  EXPECT_EQ(valid, len - 2 * 19);
  ASSERT_TRUE(m.fit.valid);
  EXPECT_NEAR(m.fit.centre_value, shift, 0.1);
  EXPECT_NEAR(m.fit.slope, 0.0, 0.01);
  const std::string json = histogram_match_json(m);
  EXPECT_EQ(json.rfind("{\"displacement\":[", 0), 0u);
  EXPECT_NE(json.find("\"valid\":[false,"), std::string::npos);
  EXPECT_NE(json.find("\"flow\":"), std::string::npos);
  EXPECT_FALSE(match_histograms(prev, std::vector<HistValue>(10, 0), 9, 10, true, m, err));
  EXPECT_FALSE(match_histograms(prev, cur, 0, 10, true, m, err));
  EXPECT_NE(err.find("--half-window"), std::string::npos);
  EXPECT_FALSE(match_histograms(prev, cur, 9, 1000, true, m, err));
}

// prev and cur = prev moved by `shift` bins, with positions 90..99 of cur replaced by unrelated texture.
constexpr int kOutlierLen = 128;
void outlier_pair(int shift, std::vector<HistValue>& prev, std::vector<HistValue>& cur) {
  const std::vector<HistValue> base = texture(kOutlierLen + shift, 7);
  prev.assign(base.begin() + shift, base.end());
  cur.assign(base.begin(), base.begin() + kOutlierLen);
  const std::vector<HistValue> other = texture(kOutlierLen, 99);
  for (int x = 90; x < 100; ++x) cur[static_cast<std::size_t>(x)] = other[static_cast<std::size_t>(x)];
}

// A stretch of the current histogram that matches nothing (here: flattened to zero texture, so
// those positions match at the search edge): the trimmed fit drops its outliers, the plain
// least-squares line (the paper's) is pulled by them.
TEST(Histograms, OlsKeepsOutliersTrimmedDropsThem) {
  const int shift = 3;
  std::vector<HistValue> prev, cur;
  outlier_pair(shift, prev, cur);
  HistogramMatch ols, trimmed;
  std::string err;
  ASSERT_TRUE(match_histograms(prev, cur, 4, 10, true, ols, err, edgeflight::edgeflow::LineFitKind::kOls)) << err;
  ASSERT_TRUE(match_histograms(prev, cur, 4, 10, true, trimmed, err, edgeflight::edgeflow::LineFitKind::kTrimmed)) << err;
  ASSERT_TRUE(ols.fit.valid);
  ASSERT_TRUE(trimmed.fit.valid);
  EXPECT_EQ(ols.valid, trimmed.valid);  // the same matches; only the fit differs
  EXPECT_LT(trimmed.fit.count, ols.fit.count);
  std::printf("ols: centre %.3f slope %.4f n %d; trimmed: centre %.3f slope %.4f n %d\n", ols.fit.centre_value,
              ols.fit.slope, ols.fit.count, trimmed.fit.centre_value, trimmed.fit.slope, trimmed.fit.count);
  EXPECT_LT(std::abs(trimmed.fit.centre_value - shift), std::abs(ols.fit.centre_value - shift));
}

// --fit ols: the line is the plain least-squares line through (position, displacement) of the
// valid positions, computed here by the textbook formulas; the same outlier stretch as above, so
// a trimmed fit would differ.
TEST(Histograms, OlsIsThePlainLeastSquaresLine) {
  const int len = kOutlierLen, shift = 3;
  std::vector<HistValue> prev, cur;
  outlier_pair(shift, prev, cur);
  HistogramMatch m;
  std::string err;
  ASSERT_TRUE(match_histograms(prev, cur, 4, 10, true, m, err, edgeflight::edgeflow::LineFitKind::kOls)) << err;
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int x = 0; x < len; ++x) {
    if (!m.valid[static_cast<std::size_t>(x)]) continue;
    const double d = m.displacement[static_cast<std::size_t>(x)];
    n += 1;
    sx += x;
    sy += d;
    sxx += double(x) * x;
    sxy += x * d;
  }
  ASSERT_GT(n, 2);
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double intercept = (sy - slope * sx) / n;
  ASSERT_TRUE(m.fit.valid);
  EXPECT_EQ(m.fit.count, static_cast<int>(n));
  EXPECT_NEAR(m.fit.slope, slope, 1e-6);
  EXPECT_NEAR(m.fit.intercept, intercept, 1e-4);
  EXPECT_NEAR(m.fit.centre_value, intercept + slope * (len - 1) / 2.0, 1e-4);
}

TEST(Histograms, TooShortGivesInvalidFitNotNan) {
  HistogramMatch m;
  std::string err;
  const std::vector<HistValue> h = texture(20, 3);
  ASSERT_TRUE(match_histograms(h, h, 9, 10, true, m, err));
  EXPECT_FALSE(m.fit.valid);
  EXPECT_NE(histogram_match_json(m).find("\"flow\":null"), std::string::npos);
  EXPECT_EQ(histogram_match_text(m).find("nan"), std::string::npos);
}

TEST(FlowCsv, HeaderAndEmptyFieldsForMissingValues) {
  std::vector<FlowRow> rows(2);
  rows[0].t_s = 1.0;  // skipped frame
  rows[0].skip = SkipReason::kRepeated;
  rows[1].t_s = 1.5;
  rows[1].processed = true;
  rows[1].result.flow_x_valid = true;
  rows[1].result.flow_x_px = 0.5f;
  rows[1].result.horizon_x = 2;
  rows[1].result.horizon_y = 4;  // y invalid: horizon printed as 0
  rows[1].compute_us = 12.5;
  std::ostringstream os;
  write_flow_csv(os, rows);
  std::istringstream in(os.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,flow_x_px,flow_y_px,div_x,div_y,height_m,vx_m_s,vy_m_s,quality_x,quality_y,horizon_x,horizon_y,compute_us");
  std::getline(in, line);
  EXPECT_EQ(line, "1.000000,,,,,,,,0.0000,0.0000,0,0,");
  std::getline(in, line);
  EXPECT_EQ(line, "1.500000,0.50000,,0.000000,,,,,0.0000,0.0000,2,0,12.50");
  EXPECT_EQ(os.str().find("nan"), std::string::npos);
}

TEST(ConfigFile, KnownKeysApplyUnknownKeyNamed) {
  edgeflight::edgeflow::Config c;
  apply_config_text("half_window: 7\ngradient: sobel\ndisparity_offset_px: 2.5\n", "t.yaml", c);
  EXPECT_EQ(c.half_window, 7);
  EXPECT_EQ(c.gradient, edgeflight::edgeflow::GradientKind::kSobel);
  EXPECT_DOUBLE_EQ(c.disparity_offset_px, 2.5);
  edgeflight::edgeflow::Config d;
  apply_config_text("edgeflow:\n  search: 6\n", "n.yaml", d);
  EXPECT_EQ(d.search, 6);
  try {
    apply_config_text("half_windw: 7\n", "typo.yaml", d);
    FAIL() << "unknown key accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("half_windw"), std::string::npos) << e.what();
  }
  EXPECT_THROW(apply_config_text("gradient: laplace\n", "g.yaml", d), std::exception);
  EXPECT_THROW(apply_config_text("half_window: -3\n", "r.yaml", d), std::exception);  // validate()
  EXPECT_EQ(d.search, 6);  // a failed file leaves the config untouched
}

TEST(ConfigFile, PrintedConfigLoadsBack) {
  edgeflight::edgeflow::Config c;
  c.half_window = 6;
  c.gradient = edgeflight::edgeflow::GradientKind::kSobel;
  c.band_compensation_fraction = 0.3f;
  c.min_disparity_px = 0.4;
  const std::string printed = config_yaml(c);
  EXPECT_EQ(printed.rfind("edgeflow:\n", 0), 0u) << printed;
  edgeflight::edgeflow::Config back;
  apply_config_text(printed, "printed.yaml", back);
  EXPECT_EQ(back, c);
  EXPECT_EQ(config_yaml(back), printed);
  try {
    apply_config_text("edgeflow:\n  max_width: 2\n", "w.yaml", back);
    FAIL() << "bad value accepted";
  } catch (const std::exception& e) {
    EXPECT_EQ(std::string(e.what()), "edgeflow.max_width: value 2 outside allowed range [3, 640]");
  }
}

TEST(Eval, HeadingFrameRotates) {
  const auto a = heading_frame(1.0, 0.0, M_PI / 2, 1);
  EXPECT_NEAR(a[0], 0.0, 1e-12);
  EXPECT_NEAR(a[1], 1.0, 1e-12);
  const auto b = heading_frame(1.0, 2.0, 0.3, 0);
  EXPECT_DOUBLE_EQ(b[0], 1.0);
  EXPECT_DOUBLE_EQ(b[1], 2.0);
}

// The paper's plain method: the fields the paper describes, the board's fields kept, and valid.
TEST(PaperMethod, PaperFieldsBoardFieldsKept) {
  edgeflight::edgeflow::Config board;
  board.fov_x_rad = 1.0;
  board.baseline_m = 0.08;
  board.disparity_offset_px = -2.5;
  const edgeflight::edgeflow::Config c = paper_method_config(board);
  EXPECT_EQ(c.fit, edgeflight::edgeflow::LineFitKind::kOls);
  EXPECT_EQ(c.refine_iterations, 0);
  EXPECT_EQ(c.half_window, 9);
  EXPECT_EQ(c.search, 10);
  EXPECT_EQ(c.horizon_max, 10);
  EXPECT_TRUE(c.adaptive_horizon);
  EXPECT_EQ(c.cross_axis_fraction, 0.f);
  EXPECT_EQ(c.cross_compensation_px, 0);
  EXPECT_EQ(c.band_compensation_fraction, 0.f);
  EXPECT_FALSE(c.height_filter.enabled);
  EXPECT_EQ(c.gradient, edgeflight::edgeflow::GradientKind::kSobel);
  EXPECT_FALSE(c.subpixel);
  EXPECT_EQ(c.fov_x_rad, 1.0);
  EXPECT_EQ(c.baseline_m, 0.08);
  EXPECT_EQ(c.disparity_offset_px, -2.5);
  EXPECT_NO_THROW(c.validate());
}

// Each addition switches something on over the paper and off from the full configuration, and
// only its own fields: paper + X and full - X differ from their base, and putting the base's
// fields back gives the base again.
TEST(Ablation, EachAdditionChangesItsOwnFieldsOnly) {
  const edgeflight::edgeflow::Config full;
  const edgeflight::edgeflow::Config paper = paper_method_config(full);
  const auto variants = ablation_variants(full);
  const std::size_t n = additions().size();
  ASSERT_EQ(variants.size(), 2 * n + 2);
  EXPECT_EQ(variants[0].name, "paper");
  EXPECT_EQ(variants[0].config, paper);
  EXPECT_EQ(variants[n + 1].name, "full");
  EXPECT_EQ(variants[n + 1].config, full);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& on = variants[1 + i];
    const auto& off = variants[n + 2 + i];
    EXPECT_NE(on.config, paper) << on.name;
    EXPECT_NE(off.config, full) << off.name;
    edgeflight::edgeflow::Config back = on.config;
    additions()[i].copy(paper, back);
    EXPECT_EQ(back, paper) << on.name;
    back = off.config;
    additions()[i].copy(full, back);
    EXPECT_EQ(back, full) << off.name;
    EXPECT_NO_THROW(on.config.validate()) << on.name;
    EXPECT_NO_THROW(off.config.validate()) << off.name;
  }
  // An addition the defaults have off (band compensation) is switched on from full, with its
  // design values, and on over the paper with the same values.
  bool some_off = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (additions()[i].on(full)) continue;
    some_off = true;
    EXPECT_EQ(variants[n + 2 + i].name, std::string("full + ") + additions()[i].name);
    EXPECT_TRUE(additions()[i].on(variants[n + 2 + i].config));
    EXPECT_TRUE(additions()[i].on(variants[1 + i].config));
  }
  EXPECT_TRUE(some_off);
  for (const Addition& a : additions()) EXPECT_TRUE(a.on(every_addition_on(full))) << a.name;
  // Every field in which the paper differs from the full configuration belongs to an addition.
  edgeflight::edgeflow::Config all_on = paper;
  for (const Addition& a : additions()) a.copy(full, all_on);
  EXPECT_EQ(all_on, full);
}

TEST(Protocol, SessionListsAndFile) {
  EXPECT_EQ(parse_session("take3,take4"), (std::vector<std::string>{"take3", "take4"}));
  EXPECT_EQ(parse_session(" a  b,c "), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_THROW(parse_session(" , "), std::runtime_error);
  EXPECT_THROW(parse_session("data/take3,take4"), std::runtime_error);
  const std::string path = testing::TempDir() + "/sessions_test.txt";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("# one OptiTrack session per line\ntake1 take2\n\ntake3,take4  # same mounting\n", f);
    std::fclose(f);
  }
  const Sessions s = read_sessions_file(path);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1], (std::vector<std::string>{"take3", "take4"}));
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("take1 take2\ntake2 take3\n", f);
    std::fclose(f);
  }
  EXPECT_THROW(read_sessions_file(path), std::runtime_error);
  EXPECT_THROW(read_sessions_file(path + ".missing"), std::runtime_error);
}
