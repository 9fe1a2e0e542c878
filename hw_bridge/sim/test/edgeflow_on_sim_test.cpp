// The simulator's frames through the real EdgeFlow core: stereo height matches the true
// height and the flow matches the true velocity, in the convention the stack documents
// (content moves opposite to the camera; default mount: image +x = body right, image +y =
// body backward).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/sim/simulator.hpp"

namespace edgeflight::sim {
namespace {

struct FlowSink : SimulatorSink {
  explicit FlowSink(edgeflow::EdgeFlow& e) : flow(e) {}
  edgeflow::EdgeFlow& flow;
  GroundTruth last_camera_truth;
  struct Row {
    edgeflow::FlowResult result;
    GroundTruth truth;
  };
  std::vector<Row> rows;
  void on_ground_truth(const GroundTruth& g) override {
    if (g.trigger == GroundTruth::Trigger::kCamera) last_camera_truth = g;
  }
  void on_frame(const StereoFrameView& f) override {
    const edgeflow::ImageView left{f.left, f.width_px, f.height_px, f.width_px};
    const edgeflow::ImageView right{f.right, f.width_px, f.height_px, f.width_px};
    rows.push_back({flow.update(left, right, edgeflow::Shift{}, static_cast<double>(f.stamp_ns) * 1e-9), last_camera_truth});
  }
};

TEST(SimWithEdgeFlow, HeightAndFlowMatchTruth) {
  SimConfig c;
  c.wind.gust_std_m_s = 0.0;
  c.vehicle.drag_xy_n_s_m = 0.0;  // constant velocity once level again
  c.vehicle.initial_height_m = 1.0;
  // Per-frame flow against truth x the nominal interval: the geometry alone. With the camera's
  // irregular captures each frame's displacement spans its own true interval.
  c.camera.stamp_jitter_period_fraction = 0.0;
  edgeflow::Config ec;
  ec.disparity_offset_px = c.camera.right_disparity_offset_px;  // calibrated, as on the board
  edgeflow::EdgeFlow ef(ec);
  Simulator sim(c);
  FlowSink sink(ef);
  // Nose down then right roll for a while, then level: the vehicle keeps drifting forward-right.
  AttitudeSetpoint sp;
  sp.height_ref_m = 1.0;
  sp.armed = true;
  sp.pitch_rad = -0.06;
  sp.roll_rad = 0.03;
  sp.stamp_ns = sim.time_ns();
  sim.set_attitude_setpoint(sp);
  sim.step_until(0.4, sink);
  sp = AttitudeSetpoint{};
  sp.height_ref_m = 1.0;
  sp.armed = true;
  sp.stamp_ns = sim.time_ns();
  sim.set_attitude_setpoint(sp);
  for (int k = 1; k <= 30; ++k) {
    sp.stamp_ns = sim.time_ns();
    sim.set_attitude_setpoint(sp);
    sim.step_until(0.4 + 0.1 * k, sink);
  }
  const double fx = 0.5 * c.camera.width_px / std::tan(0.5 * c.camera.fov_x_rad);
  const double fy = 0.5 * c.camera.height_px / std::tan(0.5 * c.camera.fov_y_rad);
  const double dt = 1.0 / c.camera.rate_hz;
  int compared = 0;
  double err_x = 0.0, err_y = 0.0, err_h = 0.0;
  for (const auto& row : sink.rows) {
    if (row.truth.stamp_ns < 1'000'000'000ULL || !row.result.valid || !row.result.height_valid) continue;
    const double h = row.truth.height_m;
    // Camera velocity along the image axes (default mount): +x_img = +y_B, +y_img = -x_B.
    const double v_img_x = row.truth.v_B_m_s[1];
    const double v_img_y = -row.truth.v_B_m_s[0];
    // Image content moves opposite to the camera.
    const double expected_flow_x = -v_img_x * dt * fx / h;
    const double expected_flow_y = -v_img_y * dt * fy / h;
    err_x += std::fabs(row.result.flow_x_px - expected_flow_x);
    err_y += std::fabs(row.result.flow_y_px - expected_flow_y);
    err_h += std::fabs(row.result.height_m - h);
    ++compared;
  }
  ASSERT_GT(compared, 40);
  const double expected_y = -(-sink.rows.back().truth.v_B_m_s[0]) * dt * fy / 1.0;
  std::printf("compared %d: mean |err| flow x %.3f px, flow y %.3f px (|flow y| ~ %.2f), height %.3f m\n", compared,
              err_x / compared, err_y / compared, std::fabs(expected_y), err_h / compared);
  EXPECT_LT(err_x / compared, 0.1);
  EXPECT_LT(err_y / compared, 0.1);
  EXPECT_LT(err_h / compared, 0.05);
}

}  // namespace
}  // namespace edgeflight::sim
