// Closed loop across components, in one process and simulated time: the pocket-drone simulator's
// frames go through the real EdgeFlow core, the gyro is integrated over each axis's horizon as
// edgeflow_service does, the controller de-rotates and estimates velocity from them and its
// set-points fly the simulated vehicle. Checks the whole chain of frame and sign
// conventions (sim camera mount -> EdgeFlow flow -> de-rotation -> V -> guidance -> tilt -> motion):
// the true velocity follows the reference and the estimate follows the truth. The vehicle starts
// on the floor with its motors off: ARM spins them up and the ARMED hover takes it off.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <vector>

#include "edgeflight/controller/controller.hpp"
#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/geometry/horizon_rotation.hpp"
#include "edgeflight/sim/simulator.hpp"

namespace ctl = edgeflight::controller;
namespace sim = edgeflight::sim;
namespace ef = edgeflight::edgeflow;
namespace geo = edgeflight::geometry;
using Eigen::Vector3d;

namespace {

struct Loop : sim::SimulatorSink {
  sim::Simulator& simulator;
  ef::EdgeFlow& flow;
  ctl::Controller& controller;
  geo::GyroIntegrator gyro{geo::GyroConfig{}};
  geo::FrameStamps stamps{flow.config().horizon_max + 1};
  sim::GroundTruth truth;
  struct Row {
    double t_s;
    Vector3d v_true_B;
    Vector3d v_est_B;
    bool valid;
  };
  std::vector<Row> rows;

  Loop(sim::Simulator& s, ef::EdgeFlow& f, ctl::Controller& c) : simulator(s), flow(f), controller(c) {}

  void on_imu(const sim::ImuSample& s) override {
    ctl::ImuInput in;
    in.stamp_ns = s.stamp_ns;
    in.w_B_rad_s = Vector3d(s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]);
    in.accel_B_m_s2 = Vector3d(s.accel_m_s2[0], s.accel_m_s2[1], s.accel_m_s2[2]);
    in.accel_valid = true;
    controller.on_imu(in, s.stamp_ns);
    gyro.push(s.stamp_ns, in.w_B_rad_s);
  }
  void on_ground_truth(const sim::GroundTruth& g) override { truth = g; }
  void on_frame(const sim::StereoFrameView& f) override {
    const ef::ImageView left{f.left, f.width_px, f.height_px, f.width_px};
    const ef::ImageView right{f.right, f.width_px, f.height_px, f.width_px};
    const ef::FlowResult r = flow.update(left, right, ef::Shift{}, static_cast<double>(f.stamp_ns) * 1e-9);
    ctl::FlowInput in;
    in.source_stamp_ns = f.stamp_ns;
    in.flow_x_px = r.flow_x_px;
    in.flow_y_px = r.flow_y_px;
    in.div_x = r.div_x;
    in.div_y = r.div_y;
    in.height_valid = r.height_valid;
    in.height_m = r.height_valid ? r.height_m : 0.f;
    in.quality_x = r.flow_x_valid ? r.quality_x : 0.f;
    in.quality_y = r.flow_y_valid ? r.quality_y : 0.f;
    in.horizon_x = r.horizon_x;
    in.horizon_y = r.horizon_y;
    in.dt_s = r.dt_s;
    // The rotation edgeflow_service publishes: the gyro over the frames each axis compared.
    if (r.status == ef::Status::kFirstFrame || r.status == ef::Status::kSizeChanged) stamps.clear();
    stamps.push(f.stamp_ns);
    const auto rot = geo::rotation_over_horizons(gyro, stamps, r.horizon_x, r.horizon_y);
    in.rotation.valid = rot.valid;
    in.rotation.dtheta_x_B_rad = rot.dtheta_x_B_rad;
    in.rotation.dtheta_y_B_rad = rot.dtheta_y_B_rad;
    in.rotation.w_B_rad_s = rot.w_B_rad_s;
    // Delivered at stamp + exposure/2: "now" is the simulator's time.
    controller.on_flow(in, simulator.time_ns());
    apply(controller.step(simulator.time_ns()));
    const auto& e = controller.estimate();
    rows.push_back({static_cast<double>(f.stamp_ns) * 1e-9, Vector3d(truth.v_B_m_s[0], truth.v_B_m_s[1], truth.v_B_m_s[2]),
                    e.v_B_m_s, e.valid});
  }
  void apply(const ctl::AttitudeSetpoint& sp) {
    sim::AttitudeSetpoint s;
    s.stamp_ns = simulator.time_ns();
    s.roll_rad = sp.roll_rad;
    s.pitch_rad = sp.pitch_rad;
    s.yaw_rate_rad_s = sp.yaw_rate_rad_s;
    s.height_ref_m = sp.height_ref_m;
    s.armed = sp.armed;
    simulator.set_attitude_setpoint(s);
  }
};

// A command from the one ground station of these tests, stamped and received now.
ctl::CommandResult send(ctl::Controller& controller, std::uint64_t now_ns, std::uint32_t& seq, ctl::CommandKind k) {
  ctl::CommandInput c;
  c.seq = ++seq;
  c.stamp_ns = now_ns;
  c.kind = static_cast<int>(k);
  c.issuer = "closed_loop";
  return controller.on_command(c, now_ns);
}

// EdgeFlow with the simulated rig's disparity offset, as a calibration finds it on the board.
ef::Config calibrated_edgeflow(const sim::SimConfig& sc) {
  ef::Config c;
  c.disparity_offset_px = sc.camera.right_disparity_offset_px;
  return c;
}

struct ScaleErrors {
  double worst = 0.0;        // largest |mean est - mean true| / |v_ref| of a phase
  double mean_signed = 0.0;  // mean over the phases of (mean est - mean true) . v_ref / |v_ref|^2: the bias
};

// Flies the phases below; checks tracking of the truth and the estimate's RMS error, and returns
// the estimate's relative scale errors.
ScaleErrors fly_phases(const ctl::ControllerConfig& config) {
  sim::SimConfig sc;  // starts standing on the floor
  sc.wind.gust_std_m_s = 0.05;
  // These phases measure the px -> angle mapping's scale bias. Frames captured off their stamps
  // add per-frame noise and, measured here, a bias of their own (calibrated mean signed error
  // +0.05 with the default capture error, +0.03 without) that would hide it;
  // closed_loop_realism_test flies the whole sensor model.
  sc.camera.stamp_jitter_period_fraction = 0.0;
  sim::Simulator simulator(sc);
  ef::EdgeFlow flow(calibrated_edgeflow(sc));
  ctl::Controller controller(config);
  Loop loop(simulator, flow, controller);

  std::uint32_t seq = 0;
  auto command = [&](ctl::CommandKind k) { return send(controller, simulator.time_ns(), seq, k); };
  struct Phase {
    double until_s;
    Vector3d v_ref;
  };
  // ARM once the inputs are alive (on the floor); ENGAGE once the ARMED hover is up (stereo
  // height valid); the first phase only settles.
  const double arm_s = 0.6, engage_s = 3.0;
  const std::vector<Phase> phases = {{3.5, Vector3d::Zero()},
                                     {8.5, Vector3d(0.0, 0.4, 0.0)},
                                     {13.5, Vector3d(0.0, -0.3, 0.0)},
                                     {18.5, Vector3d(0.3, 0.0, 0.0)}};
  double t = 0.0;
  bool armed = false, engaged = false;
  ScaleErrors errors;
  int moving_phases = 0;
  for (const auto& ph : phases) {
    while (t < ph.until_s - 1e-9) {
      t += 0.02;
      simulator.step_until(t, loop);
      if (!armed && t >= arm_s) {
        EXPECT_TRUE(simulator.vehicle_state().on_ground) << "motors off until ARM";
        EXPECT_EQ(command(ctl::CommandKind::kTakeControl), ctl::CommandResult::kAccepted);
        EXPECT_EQ(command(ctl::CommandKind::kArm), ctl::CommandResult::kAccepted);
        armed = true;
      }
      if (!engaged && t >= engage_s) {
        EXPECT_FALSE(simulator.vehicle_state().on_ground) << "the ARMED hover took off";
        EXPECT_EQ(command(ctl::CommandKind::kEngage), ctl::CommandResult::kAccepted);
        engaged = true;
      }
      ctl::ReferenceInput r;
      r.seq = ++seq;
      r.stamp_ns = simulator.time_ns();
      r.v_B_m_s = ph.v_ref;
      r.ttl_s = 0.5;
      r.issuer = "closed_loop";
      controller.on_reference(r, simulator.time_ns());
      loop.apply(controller.step(simulator.time_ns()));
    }
    if (&ph == &phases.front()) continue;
    EXPECT_EQ(controller.mode(), ctl::Mode::kVelocity) << ctl::to_string(controller.reason());
    // Last 1.5 s of the phase: tracking and estimation errors.
    double n = 0;
    Vector3d mean_true = Vector3d::Zero();
    Vector3d mean_est = Vector3d::Zero();
    double sq_est = 0;
    for (const auto& row : loop.rows) {
      if (row.t_s < ph.until_s - 1.5 || row.t_s > ph.until_s) continue;
      ++n;
      mean_true += row.v_true_B;
      mean_est += row.v_est_B;
      sq_est += (row.v_est_B.head<2>() - row.v_true_B.head<2>()).squaredNorm();
    }
    EXPECT_GT(n, 20);
    if (n < 1) return {1.0, 1.0};
    mean_true /= n;
    mean_est /= n;
    std::printf("phase until %.0f s: v_ref (%.2f, %.2f) true mean (%.3f, %.3f) estimate mean (%.3f, %.3f), RMS error %.3f m/s\n",
                ph.until_s, ph.v_ref.x(), ph.v_ref.y(), mean_true.x(), mean_true.y(), mean_est.x(), mean_est.y(),
                std::sqrt(sq_est / n));
    EXPECT_NEAR(mean_true.x(), ph.v_ref.x(), 0.1) << "phase until " << ph.until_s;
    EXPECT_NEAR(mean_true.y(), ph.v_ref.y(), 0.1) << "phase until " << ph.until_s;
    EXPECT_LT(std::sqrt(sq_est / n), 0.15) << "estimate RMS error, phase until " << ph.until_s;
    const Vector3d d = mean_est - mean_true;
    errors.worst = std::max(errors.worst, d.head<2>().norm() / ph.v_ref.norm());
    errors.mean_signed += d.head<2>().dot(ph.v_ref.head<2>()) / ph.v_ref.squaredNorm();
    ++moving_phases;
  }
  EXPECT_EQ(controller.counters().failsafes, 0u);
  EXPECT_GT(controller.counters().flow.accepted, 300u);
  if (moving_phases > 0) errors.mean_signed /= moving_phases;
  std::printf("scale error: worst %.3f, mean signed %+.3f\n", errors.worst, errors.mean_signed);
  return errors;
}

TEST(ClosedLoopSim, VelocityFollowsReferenceThroughEdgeFlowAndController) {
  const ScaleErrors e = fly_phases(ctl::ControllerConfig{});
  // The paper's px -> angle mapping (p FOV / w) reads a pinhole camera's flow up to 8.5 % low.
  EXPECT_LT(e.worst, 0.12);
  EXPECT_LT(e.mean_signed, -0.02) << "the uncalibrated mapping should read low";
}

TEST(ClosedLoopSim, PinholeCalibratedFlowScaleRemovesTheBias) {
  ctl::ControllerConfig c;
  const auto& cam = c.camera;
  const double fx = (cam.width_px / 2.0) / std::tan(cam.fov_x_rad / 2.0);
  const double fy = (cam.height_px / 2.0) / std::tan(cam.fov_y_rad / 2.0);
  c.estimator.flow_scale_x = cam.width_px / (fx * cam.fov_x_rad);
  c.estimator.flow_scale_y = cam.height_px / (fy * cam.fov_y_rad);
  // The bias is the systematic part: the mean signed error over the phases. A single phase's
  // 1.5 s window still carries EdgeFlow's own error at that speed (up to ~6 % with the defaults).
  const ScaleErrors e = fly_phases(c);
  EXPECT_LT(std::abs(e.mean_signed), 0.04);
  EXPECT_LT(e.worst, 0.08);
}

// LAND on the simulated camera: the controller disarms only once the vehicle is on the ground
// (touchdown from the height reference, the stereo height and no vertical motion, held for
// touchdown_confirm_s), never from the first low stereo sample on the way down.
TEST(ClosedLoopSim, LandingDisarmsOnlyOnTheGround) {
  sim::SimConfig sc;
  sim::Simulator simulator(sc);
  ef::EdgeFlow flow(calibrated_edgeflow(sc));
  ctl::ControllerConfig config;
  ctl::Controller controller(config);
  Loop loop(simulator, flow, controller);
  std::uint32_t seq = 0;
  auto command = [&](ctl::CommandKind k) { return send(controller, simulator.time_ns(), seq, k); };
  double t = 0.0, land_at = -1.0, disarm_at = -1.0, disarm_height = NAN, contact_at = -1.0, fastest_down = 0.0;
  while (t < 20.0 && disarm_at < 0) {
    t += 0.02;
    simulator.step_until(t, loop);
    if (seq == 0 && t >= 0.6) {  // on the floor; ARM takes off
      EXPECT_EQ(command(ctl::CommandKind::kTakeControl), ctl::CommandResult::kAccepted);
      EXPECT_EQ(command(ctl::CommandKind::kArm), ctl::CommandResult::kAccepted);
    }
    if (seq == 2 && t >= 3.0) EXPECT_EQ(command(ctl::CommandKind::kHover), ctl::CommandResult::kAccepted);
    if (land_at < 0 && t >= 6.0) {
      EXPECT_EQ(command(ctl::CommandKind::kLand), ctl::CommandResult::kAccepted);
      land_at = t;
    }
    loop.apply(controller.step(simulator.time_ns()));
    if (land_at > 0 && contact_at < 0) {
      fastest_down = std::max(fastest_down, loop.truth.v_W_m_s[2]);
      if (simulator.vehicle_state().on_ground) contact_at = t;
    }
    if (land_at > 0 && controller.mode() == ctl::Mode::kDisarmed) {
      disarm_at = t;
      disarm_height = loop.truth.height_m;
    }
  }
  const auto& e = controller.estimate();
  ASSERT_GT(disarm_at, 0.0) << "never disarmed; mode " << ctl::to_string(controller.mode()) << ", height reference "
                            << controller.setpoint().height_ref_m << ", estimate valid " << e.valid << " v_z "
                            << e.v_B_m_s.z() << " height " << e.height_m << " (" << ctl::to_string(e.height_source)
                            << "), true height " << loop.truth.height_m << ", contact at " << contact_at;
  std::printf("land at %.1f s: ground contact %.2f s later at up to %.3f m/s down, DISARMED %.2f s after contact "
              "at a true height of %.3f m\n",
              land_at, contact_at - land_at, fastest_down, disarm_at - contact_at, disarm_height);
  ASSERT_GT(contact_at, 0.0) << "disarmed without touching the ground";
  EXPECT_LE(disarm_height, 0.05);
  EXPECT_GE(disarm_at, contact_at);
  EXPECT_LT(fastest_down, 0.5);
}

}  // namespace
