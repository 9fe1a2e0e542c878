// The pose-driven simulator (TrajectorySimulator) on synthetic OptiTrack tracks: frames rendered
// along a straight line give the EdgeFlow velocity of that line with the sign and axes of the
// stack's convention (camera velocity along image +x / +y; default mount: image +x = body right,
// image +y = body backward; OptiTrack (X, Y up, Z) -> W = (X, Z, -Y)), and the IMU derived from
// the poses reads the rates and specific force of the motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/sim/trajectory.hpp"
#include "effects_off.hpp"

namespace edgeflight::sim {
namespace {

constexpr double kHeightM = 1.0;

// OptiTrack rows (log_t, ot_t, X, Y, Z, roll, pitch, yaw [deg]) at 100 Hz over [0, duration].
dataset::OptiTrackTrack line_track(double vX, double vZ, double yaw_rate_deg_s, double duration_s) {
  std::vector<std::array<double, 8>> rows;
  for (int i = 0; i * 0.01 <= duration_s; ++i) {
    const double t = i * 0.01;
    rows.push_back({t, t, vX * t, kHeightM, vZ * t, 0.0, 0.0, yaw_rate_deg_s * t});
  }
  return dataset::OptiTrackTrack(rows, 0, {});
}

std::vector<double> stamps(double from_s, double to_s, double rate_hz) {
  std::vector<double> s;
  for (double t = from_s; t <= to_s; t += 1.0 / rate_hz) s.push_back(t);
  return s;
}

struct Sink : SimulatorSink {
  explicit Sink(edgeflow::EdgeFlow& e) : flow(e) {}
  edgeflow::EdgeFlow& flow;
  std::vector<edgeflow::FlowResult> results;
  std::vector<ImuSample> imu;
  int camera_truths = 0;
  void on_imu(const ImuSample& s) override { imu.push_back(s); }
  void on_ground_truth(const GroundTruth& g) override { camera_truths += g.trigger == GroundTruth::Trigger::kCamera; }
  void on_frame(const StereoFrameView& f) override {
    const edgeflow::ImageView left{f.left, f.width_px, f.height_px, f.width_px};
    const edgeflow::ImageView right{f.right, f.width_px, f.height_px, f.width_px};
    results.push_back(flow.update(left, right, edgeflow::Shift{}, static_cast<double>(f.stamp_ns) * 1e-9));
  }
};

TEST(TrajectorySimulator, StraightLineGivesItsVelocityInImageAxes) {
  SimConfig c;
  // X north 0.3 m/s, Z east -0.2 m/s, yaw 0: body forward 0.3, right -0.2 -> camera along
  // image +x (body right) -0.2 m/s, along image +y (body backward) -0.3 m/s.
  const double vX = 0.3, vZ = -0.2;
  const double expect_x = vZ, expect_y = -vX;
  const std::vector<double> st = stamps(0.5, 5.5, 10.0);
  TrajectorySimulator ts(c, line_track(vX, vZ, 0.0, 6.0), st);
  edgeflow::EdgeFlow ef(edgeflow::Config{});
  Sink sink(ef);
  ts.run_to_end(sink);
  ASSERT_EQ(sink.results.size(), st.size());
  EXPECT_TRUE(ts.finished());
  EXPECT_EQ(ts.counters().frames_held, 0u);
  EXPECT_EQ(sink.camera_truths, static_cast<int>(st.size()));  // every stamp has the derivative windows inside the track
  double sum_x = 0.0, sum_y = 0.0;
  int n = 0;
  for (std::size_t k = 5; k < sink.results.size(); ++k) {
    const edgeflow::FlowResult& r = sink.results[k];
    if (!r.flow_x_valid || !r.flow_y_valid) continue;
    sum_x += geometry::velocity_from_flow(r.flow_x_px, kHeightM, c.camera.fov_x_rad, c.camera.width_px, r.dt_x_s);
    sum_y += geometry::velocity_from_flow(r.flow_y_px, kHeightM, c.camera.fov_y_rad, c.camera.height_px, r.dt_y_s);
    ++n;
  }
  ASSERT_GT(n, 35);
  std::printf("EdgeFlow mean velocity (%.3f, %.3f) m/s, trajectory (%.3f, %.3f)\n", sum_x / n, sum_y / n, expect_x, expect_y);
  EXPECT_NEAR(sum_x / n, expect_x, 0.03);
  EXPECT_NEAR(sum_y / n, expect_y, 0.03);
}

TEST(TrajectorySimulator, ImuFromThePoses) {
  SimConfig c;
  const double yaw_rate_deg_s = 20.0;
  // The clock starts at the first frame, 0.05 s: the acceleration's window (2 x 0.1 s) leaves the track until 0.2 s.
  TrajectorySimulator ts(c, line_track(0.3, 0.0, yaw_rate_deg_s, 3.0), stamps(0.05, 2.5, 10.0));
  edgeflow::EdgeFlow ef(edgeflow::Config{});
  Sink sink(ef);
  ts.run_to_end(sink);
  ASSERT_GT(sink.imu.size(), 500u);
  EXPECT_GT(ts.counters().imu_skipped, 0u);  // the derivative windows at the ends of the track
  std::array<double, 3> gyro{}, accel{};
  for (const ImuSample& s : sink.imu) {
    for (std::size_t i = 0; i < 3; ++i) {
      gyro[i] += s.gyro_rad_s[i] / static_cast<double>(sink.imu.size());
      accel[i] += s.accel_m_s2[i] / static_cast<double>(sink.imu.size());
    }
  }
  EXPECT_NEAR(gyro[0], 0.0, 0.01);
  EXPECT_NEAR(gyro[1], 0.0, 0.01);
  // The logged yaw turns about Y up, i.e. about -z_B: a negative rate about z_B (down).
  EXPECT_NEAR(gyro[2], -yaw_rate_deg_s * kPi / 180.0, 0.01);
  // Constant velocity in W (the body turns under it): only gravity's reaction, along -z_B.
  EXPECT_NEAR(accel[0], 0.0, 0.05);
  EXPECT_NEAR(accel[1], 0.0, 0.05);
  EXPECT_NEAR(accel[2], -c.vehicle.gravity_m_s2, 0.05);
}

// Marker jitter in the log (here +-0.5 deg of pitch alternating at 50 Hz on a straight line) is
// not rendered as camera motion: the pose is the box average over the truth's window, in which
// the jitter cancels; the logged pose (smooth_pose = false) keeps it.
TEST(TrajectorySimulator, RendersThePoseAveragedOverTheTruthWindow) {
  std::vector<std::array<double, 8>> rows;
  for (int i = 0; i <= 300; ++i) {
    const double t = i * 0.02;
    rows.push_back({t, t, 0.3 * t, kHeightM, 0.0, 0.0, (i % 2 ? 0.5 : -0.5), 0.0});
  }
  const dataset::OptiTrackTrack track(rows, 0, {});
  SimConfig c;
  for (const bool smooth : {true, false}) {
    TrajectoryOptions o;
    o.smooth_pose = smooth;
    TrajectorySimulator ts(c, track, {1.0, 2.0}, o);
    double worst_pitch_deg = 0.0;
    for (double t = 1.0; t < 5.0; t += 0.02) {
      BodyPose p;
      ASSERT_TRUE(ts.pose_at(t, p));
      worst_pitch_deg = std::max(worst_pitch_deg, std::abs(p.rpy_rad[1]) * 180.0 / kPi);
      if (smooth) EXPECT_NEAR(p.p_WB_m[0], 0.3 * t, 1e-9) << t;  // a line's box average is the line
    }
    if (smooth) {
      EXPECT_LT(worst_pitch_deg, 0.05);
    } else {
      EXPECT_NEAR(worst_pitch_deg, 0.5, 1e-9);
    }
  }
  // Where the window leaves the track, the interpolated pose is used.
  TrajectorySimulator ts(c, track, {1.0}, {});
  BodyPose p;
  ASSERT_TRUE(ts.pose_at(5.95, p));
  EXPECT_NEAR(p.p_WB_m[0], 0.3 * 5.95, 1e-9);
}

struct FrameSink : SimulatorSink {
  std::vector<std::vector<std::uint8_t>> left;
  std::vector<std::uint64_t> stamps_ns;
  void on_frame(const StereoFrameView& f) override {
    left.emplace_back(f.left, f.left + static_cast<std::size_t>(f.width_px) * static_cast<std::size_t>(f.height_px));
    stamps_ns.push_back(f.stamp_ns);
  }
};

FrameSink fly_line(double jitter_period_fraction, double repeat_rate, TrajectoryCounters& counters) {
  SimConfig c;
  c.camera = test::clean_camera();
  c.camera.stamp_jitter_period_fraction = jitter_period_fraction;  // of the take's 0.1 s interval
  c.camera.frame_repeat_rate = repeat_rate;
  TrajectorySimulator ts(c, line_track(0.3, 0.0, 0.0, 6.0), stamps(0.5, 5.5, 10.0));
  FrameSink sink;
  ts.run_to_end(sink);
  counters = ts.counters();
  return sink;
}

// The frames keep the take's logged stamps but are exposed at stamp - error (the camera's stamp
// error), and repeat the previous frame's pixels at the camera's repeat rate.
TEST(TrajectorySimulator, ExposesAtTheStampErrorAndRepeatsFrames) {
  TrajectoryCounters exact, again, timed;
  const FrameSink a = fly_line(0.0, 0.0, exact);
  const FrameSink a2 = fly_line(0.0, 0.0, again);
  const FrameSink b = fly_line(0.1, 0.2, timed);
  ASSERT_EQ(a.left.size(), b.left.size());
  EXPECT_EQ(a.stamps_ns, b.stamps_ns);
  EXPECT_EQ(a.left, a2.left);  // deterministic: differences below come from the timing alone
  EXPECT_EQ(exact.frames_repeated, 0u);
  EXPECT_GT(timed.frames_repeated, 2u);
  std::uint64_t identical_to_previous = 0, moved_by_the_error = 0, fresh = 0;
  for (std::size_t k = 1; k < b.left.size(); ++k) {
    if (b.left[k] == b.left[k - 1]) {
      ++identical_to_previous;
    } else {
      ++fresh;
      moved_by_the_error += b.left[k] != a.left[k];
    }
  }
  EXPECT_EQ(identical_to_previous, timed.frames_repeated);  // the camera moves: only repeats match
  // 0.3 m/s x ~10 ms is ~0.35 px at 1 m: most fresh frames differ from the exactly timed ones.
  EXPECT_GT(moved_by_the_error, fresh * 3 / 4);
}

// A take whose stamps lag their exposures by L: frame k shows the pose of t_k - L, the same
// frame as a take stamped t_k - L without the lag; the stamps it carries stay t_k.
TEST(TrajectorySimulator, StampLatencyExposesEarlier) {
  SimConfig c;
  c.camera = test::clean_camera();
  const dataset::OptiTrackTrack track = line_track(0.3, 0.1, 0.0, 6.0);
  const std::vector<double> st = stamps(1.0, 5.0, 10.0);
  std::vector<double> st_early;
  for (double t : st) st_early.push_back(t - 0.1);
  TrajectoryOptions lagged;
  lagged.stamp_latency_s = 0.1;
  TrajectorySimulator a(c, track, st, lagged);
  TrajectorySimulator b(c, track, st_early, {});
  TrajectorySimulator same_stamps(c, track, st, {});
  FrameSink fa, fb, fc;
  a.run_to_end(fa);
  b.run_to_end(fb);
  same_stamps.run_to_end(fc);
  ASSERT_EQ(fa.left.size(), st.size());
  EXPECT_EQ(fa.left, fb.left);
  EXPECT_EQ(fa.stamps_ns, fc.stamps_ns);
  EXPECT_NE(fa.left, fc.left);
  lagged.stamp_latency_s = 2.0;
  EXPECT_THROW(TrajectorySimulator(c, track, st, lagged), std::invalid_argument);
}

TEST(TrajectorySimulator, RejectsAnEmptyTrackOrNoStamps) {
  SimConfig c;
  EXPECT_THROW(TrajectorySimulator(c, dataset::OptiTrackTrack{}, {1.0}), std::invalid_argument);
  EXPECT_THROW(TrajectorySimulator(c, line_track(0.1, 0.0, 0.0, 1.0), {}), std::invalid_argument);
}

}  // namespace
}  // namespace edgeflight::sim
