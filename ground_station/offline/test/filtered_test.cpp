// The filtered rows' runner (filtered.hpp) on synthetic takes with known motion.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/offline/filtered.hpp"

namespace {

using edgeflight::offline::FilteredOptions;
using edgeflight::offline::FilteredSeries;
using edgeflight::offline::FrameMeasurement;
using edgeflight::offline::GyroSample;

constexpr double kPi = 3.14159265358979323846;

// Image-x flow [px/frame] a camera at height h moving at v along +x_C sees (the inverse of
// velocity_from_flow: V = -h tan(p FOV / w) / dt), written out so the test does not reuse it.
double flow_for_velocity(double v_m_s, double h_m, double fov_rad, int size_px, double dt_s) {
  return -std::atan(v_m_s * dt_s / h_m) * size_px / fov_rad;
}

FrameMeasurement measurement(double fx, double fy, double dt_s, int horizon) {
  FrameMeasurement m;
  m.kind = FrameMeasurement::Kind::kResult;
  m.flow.flow_x_px = static_cast<float>(fx);
  m.flow.flow_y_px = static_cast<float>(fy);
  m.flow.quality_x = m.flow.quality_y = 0.8f;
  m.flow.height_m = 1.2f;
  m.flow.height_valid = true;
  m.flow.horizon_x = m.flow.horizon_y = horizon;
  m.flow.dt_s = static_cast<float>(dt_s);
  return m;
}

std::vector<GyroSample> gyro_of(double t_end_s, double rate_hz, double (*roll_rate)(double), double (*pitch_rate)(double)) {
  std::vector<GyroSample> g;
  for (int k = 0; k / rate_hz <= t_end_s; ++k) {
    const double t = k / rate_hz;
    g.push_back({t, Eigen::Vector3d(roll_rate(t), pitch_rate(t), 0.0)});
  }
  return g;
}
double zero_rate(double) { return 0.0; }

double mse(const std::vector<double>& a, const std::vector<std::uint8_t>& ok, double truth) {
  double s = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!ok[i]) continue;
    s += (a[i] - truth) * (a[i] - truth);
    ++n;
  }
  return n > 0 ? s / n : NAN;
}

}  // namespace

// A constant velocity seen through per-frame noise: the filter's estimate is closer to the truth
// than the frames' own velocities, and it exists on every frame after the first result.
TEST(Filtered, ConstantVelocityFilteredBeatsRaw) {
  const FilteredOptions opt;  // controller_service's defaults
  const auto& cam = opt.controller.camera;
  const double vx = 0.4, vy = -0.25, h = 1.2, dt = 0.04;
  const int frames = 400;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);  // px/frame
  std::vector<double> t(frames);
  std::vector<FrameMeasurement> m(frames);
  std::vector<double> raw_x(frames), raw_y(frames);
  std::vector<std::uint8_t> raw_ok(frames, 0);
  for (int i = 0; i < frames; ++i) {
    t[i] = 0.5 + i * dt;
    if (i == 0) {
      m[i].kind = FrameMeasurement::Kind::kRestart;
      continue;
    }
    const double fx = flow_for_velocity(vx, h, cam.fov_x_rad, cam.width_px, dt) + noise(rng);
    const double fy = flow_for_velocity(vy, h, cam.fov_y_rad, cam.height_px, dt) + noise(rng);
    m[i] = measurement(fx, fy, dt, 1);
    raw_x[i] = edgeflight::geometry::velocity_from_flow(static_cast<float>(fx), h, cam.fov_x_rad, cam.width_px, dt);
    raw_y[i] = edgeflight::geometry::velocity_from_flow(static_cast<float>(fy), h, cam.fov_y_rad, cam.height_px, dt);
    raw_ok[i] = 1;
  }
  const FilteredSeries f = edgeflight::offline::run_filtered(t, m, gyro_of(t.back() + 1.0, 100.0, zero_rate, zero_rate), opt);
  ASSERT_EQ(f.valid.size(), static_cast<std::size_t>(frames));
  EXPECT_EQ(f.results, frames - 1);
  EXPECT_EQ(f.rotation_valid, frames - 1);
  for (int i = 0; i < frames; ++i) EXPECT_EQ(f.valid[i], raw_ok[i]) << "frame " << i;
  const double raw_mse = mse(raw_x, raw_ok, vx) + mse(raw_y, raw_ok, vy);
  const double filt_mse = mse(f.vx, f.valid, vx) + mse(f.vy, f.valid, vy);
  EXPECT_GT(raw_mse, 1e-3);  // the noise is really there
  EXPECT_LT(filt_mse, 0.5 * raw_mse) << "raw " << raw_mse << " filtered " << filt_mse;
  // The filter follows the truth, not only shrinks the noise: its mean is the velocity.
  double mean_x = 0.0;
  for (int i = 1; i < frames; ++i) mean_x += f.vx[i] / (frames - 1);
  EXPECT_NEAR(mean_x, vx, 0.02);
}

namespace {
// Rocking of a hand-held board: a few tenths of a rad/s about body x and y.
double roll_rate(double t) { return 0.6 * std::cos(2.0 * kPi * 0.7 * t); }
double pitch_rate(double t) { return -0.4 * std::sin(2.0 * kPi * 0.45 * t + 0.3); }
double roll_angle(double t) { return 0.6 / (2.0 * kPi * 0.7) * std::sin(2.0 * kPi * 0.7 * t); }
double pitch_angle(double t) { return 0.4 / (2.0 * kPi * 0.45) * std::cos(2.0 * kPi * 0.45 * t + 0.3); }

// A hovering camera that only rotates, at the dataset's irregular ~7 Hz, some results over a
// horizon of 2 frames. Default mounting (camera yaw +90 deg on the body): rotation flow
// x = +(w/FOV_x) * roll, y = +(h/FOV_y) * pitch (controller_service README), per frame of the horizon.
FilteredSeries rotation_only(bool derotate) {
  FilteredOptions opt;
  opt.controller.estimator.derotate = derotate;
  const auto& cam = opt.controller.camera;
  std::vector<double> t;
  std::vector<FrameMeasurement> m;
  double ti = 0.3;
  for (int i = 0; i < 200; ++i) {
    t.push_back(ti);
    ti += (i % 3 == 0) ? 0.12 : 0.16;
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i == 0) {
      m.push_back({FrameMeasurement::Kind::kRestart, {}});
      continue;
    }
    const int n = (i >= 2 && i % 4 == 0) ? 2 : 1;
    const double t0 = t[i - static_cast<std::size_t>(n)], t1 = t[i];
    const double fx = cam.width_px / cam.fov_x_rad * (roll_angle(t1) - roll_angle(t0)) / n;
    const double fy = cam.height_px / cam.fov_y_rad * (pitch_angle(t1) - pitch_angle(t0)) / n;
    m.push_back(measurement(fx, fy, (t1 - t0) / n, n));
  }
  return edgeflight::offline::run_filtered(t, m, gyro_of(t.back() + 1.0, 100.0, roll_rate, pitch_rate), opt);
}

double rms(const FilteredSeries& f) {
  double s = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < f.valid.size(); ++i) {
    if (!f.valid[i]) continue;
    s += f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i];
    ++n;
  }
  return n > 0 ? std::sqrt(s / n) : NAN;
}
}  // namespace

// Pure rotation, no translation: de-rotated with the gyro the velocity is (nearly) zero; without
// de-rotation the rotation reads as motion.
TEST(Filtered, RotationOnlyGivesZeroVelocityWithDerotation) {
  const FilteredSeries on = rotation_only(true);
  const FilteredSeries off = rotation_only(false);
  EXPECT_EQ(on.results, 199);
  EXPECT_EQ(on.rotation_valid, 199);
  EXPECT_GT(off.results, 190);
  EXPECT_LT(rms(on), 0.01) << "with de-rotation";
  EXPECT_GT(rms(off), 0.1) << "without de-rotation";
}

// No gyro at a frame (a tracking gap): the result carries no rotation, the controller does not
// measure it (the filter predicts), and the estimate is the last one.
TEST(Filtered, FrameWithoutGyroIsNotMeasured) {
  const FilteredOptions opt;
  std::vector<double> t = {1.0, 1.1, 1.2, 1.3};
  std::vector<FrameMeasurement> m(4);
  m[0].kind = FrameMeasurement::Kind::kRestart;
  for (int i = 1; i < 4; ++i) m[i] = measurement(-2.0, 1.0, 0.1, 1);
  m[3].flow.flow_x_px = 5.0f;  // would change the estimate if it were used
  std::vector<GyroSample> g;
  for (int k = 0; k <= 120; ++k) g.push_back({k * 0.01, Eigen::Vector3d::Zero()});  // ends at 1.2 s
  const FilteredSeries f = edgeflight::offline::run_filtered(t, m, g, opt);
  EXPECT_EQ(f.rotation_valid, 2);
  ASSERT_TRUE(f.valid[2]);
  ASSERT_TRUE(f.valid[3]);
  EXPECT_DOUBLE_EQ(f.vx[3], f.vx[2]);
}

TEST(Filtered, ControllerConfigFileKeysAndErrors) {
  edgeflight::controller::ControllerConfig c;
  edgeflight::offline::apply_controller_config_text(
      "controller:\n  estimator:\n    derotate: false\n    meas_std_m_s: 0.1\n  node:\n    status_rate_hz: 5\n", "t.yaml", c);
  EXPECT_FALSE(c.estimator.derotate);
  EXPECT_DOUBLE_EQ(c.estimator.meas_std_m_s, 0.1);
  edgeflight::controller::ControllerConfig d;
  try {
    edgeflight::offline::apply_controller_config_text("controller:\n  estimator:\n    derotat: false\n", "t.yaml", d);
    FAIL() << "unknown key accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("derotat"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(d.estimator.derotate);  // a failed file changes nothing
  EXPECT_THROW(edgeflight::offline::apply_controller_config_text("controller:\n  estimator:\n    meas_std_m_s: -1\n",
                                                                 "t.yaml", d),
               std::exception);
}
