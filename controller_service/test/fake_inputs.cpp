// controller_test_inputs: a scripted stand-in for hw_bridge + edgeflow_service + ground station,
// for multi-process tests of controller_service. Publishes on a real domain:
//   ImuSample at 500 Hz: roll rate A sin(2 pi f t) (--roll-rate-amp, --roll-rate-hz);
//   EdgeFlowResult at 25 Hz: flow_x = translation (--flow-x-px) + the rotational flow the roll
//     causes over each frame (so a correct de-rotation leaves the translation), height 1 m;
//   Command TAKE_CONTROL at the start, ARM at --arm-at, ENGAGE at --engage-at (each sent 3 times with the same seq/stamp:
//     re-deliveries must be ignored);
//   VelocityReference (--ref-vx, --ref-vy, TTL --ttl) at 10 Hz from --ref-from to --ref-until;
// flow stops at --flow-until (< 0: never); at --nan-flow-at one extra flow result with NaN flow
// and an out-of-order stamp are sent (both must be rejected). Times in seconds after all four
// writers matched.
// Runs until SIGTERM / SIGINT.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "edgeflight/runtime/app.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"

namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kImuPeriodNs = 2'000'000;
constexpr int kImuPerFrame = 20;  // 25 Hz frames
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"controller_test_inputs: scripted inputs for controller_service tests"};
  runtime::CommonOptions common;
  runtime::add_common_options(app, common, false);
  double flow_x_px = 0.0, roll_amp = 0.0, roll_hz = 2.0, arm_at = 1.0, engage_at = 1.5, ref_from = 1.5,
         ref_until = 4.0, flow_until = 6.0, ttl = 0.5, ref_vx = 0.0, ref_vy = 0.5, wait_match = 20.0,
         nan_flow_at = -1.0;
  double fov_x = 57.4 * kPi / 180.0;
  app.add_option("--flow-x-px", flow_x_px);
  app.add_option("--roll-rate-amp", roll_amp, "rad/s");
  app.add_option("--roll-rate-hz", roll_hz);
  app.add_option("--arm-at", arm_at);
  app.add_option("--engage-at", engage_at);
  app.add_option("--ref-from", ref_from);
  app.add_option("--ref-until", ref_until);
  app.add_option("--flow-until", flow_until);
  app.add_option("--ttl", ttl);
  app.add_option("--ref-vx", ref_vx);
  app.add_option("--ref-vy", ref_vy);
  app.add_option("--wait-match", wait_match);
  app.add_option("--nan-flow-at", nan_flow_at);
  return runtime::run_main("controller_test_inputs", argc, argv, app, common, [&] {
    auto opts = runtime::node_options(common, "controller_test_inputs");
    opts.heartbeat_period_s = 0;
    runtime::Node node(opts);
    auto& imu_pub = node.advertise<msg::ImuSample>(node.topic(runtime::topic::kImu), runtime::QosPreset::kSensor);
    auto& flow_pub = node.advertise<msg::EdgeFlowResult>(node.topic(runtime::topic::kFlow), runtime::QosPreset::kSensor);
    auto& cmd_pub = node.advertise<msg::Command>(node.topic(runtime::topic::kCommand), runtime::QosPreset::kCommand);
    auto& ref_pub = node.advertise<msg::VelocityReference>(node.topic(runtime::topic::kVelocityReference), runtime::QosPreset::kCommand);
    const std::uint64_t wait_start = runtime::monotonic_ns();
    while (imu_pub.matched() == 0 || flow_pub.matched() == 0 || cmd_pub.matched() == 0 || ref_pub.matched() == 0) {
      if (node.executor().spin_for(10'000'000) != 0 || node.executor().stopping()) return 0;
      if (runtime::monotonic_ns() - wait_start > static_cast<std::uint64_t>(wait_match * 1e9)) {
        std::fprintf(stderr, "controller_test_inputs: controller did not match\n");
        return 1;
      }
    }
    node.executor().spin_for(500'000'000);  // let the readers finish matching the writers
    std::printf("matched\n");
    std::fflush(stdout);

    const std::uint64_t t0_mono = runtime::monotonic_ns();
    const std::uint64_t t0_sensor = runtime::realtime_ns();
    std::uint64_t tick = 0;
    std::uint32_t flow_seq = 0, ref_seq = 0, cmd_seq = 0;
    bool armed_sent = false, engaged_sent = false, nan_sent = false;
    double next_ref_s = ref_from;
    msg::ImuSample imu;
    msg::EdgeFlowResult flow;
    const double w_over_fov = 128.0 / fov_x;
    auto roll_angle = [&](double t) { return roll_hz > 0 ? -roll_amp / (2 * kPi * roll_hz) * std::cos(2 * kPi * roll_hz * t) : 0.0; };
    auto send_command = [&](msg::CommandKind kind) {
      msg::Command c;
      c.seq(++cmd_seq);
      c.stamp_ns(runtime::realtime_ns());
      c.kind(kind);
      c.issuer("controller_test_inputs");
      for (int i = 0; i < 3; ++i) cmd_pub.publish(c);
      std::printf("command %u sent\n", cmd_seq);
      std::fflush(stdout);
    };
    send_command(msg::CMD_TAKE_CONTROL);  // seq 1: the controller obeys nobody before this
    node.executor().add_timer(kImuPeriodNs, [&] {
      ++tick;
      const double t = static_cast<double>(tick * kImuPeriodNs) * 1e-9;  // sensor time since start
      const std::uint64_t stamp = t0_sensor + tick * kImuPeriodNs;
      imu.stamp_ns(stamp);
      imu.seq(static_cast<std::uint32_t>(tick));
      imu.gyro_rad_s({roll_amp * std::sin(2 * kPi * roll_hz * t), 0.0, 0.0});
      imu.accel_m_s2({0.0, 0.0, -9.81});
      imu.accel_valid(true);
      imu_pub.publish(imu);
      const double elapsed = static_cast<double>(runtime::monotonic_ns() - t0_mono) * 1e-9;
      if (tick % kImuPerFrame == 0 && (flow_until < 0 || elapsed < flow_until)) {
        const double dt = kImuPerFrame * kImuPeriodNs * 1e-9;
        // Roll right moves content toward image +x (camera x = body right).
        const double rot_px = w_over_fov * (roll_angle(t) - roll_angle(t - dt));
        flow.stamp_ns(runtime::realtime_ns());
        flow.seq(flow_seq);
        flow.source_stamp_ns(stamp);
        flow.source_seq(flow_seq++);
        flow.flow_x_px(static_cast<float>(flow_x_px + rot_px));
        flow.flow_y_px(0.f);
        flow.height_m(1.0f);
        flow.height_valid(true);
        flow.quality_x(0.9f);
        flow.quality_y(0.9f);
        flow.horizon_x(1);
        flow.horizon_y(1);
        flow.dt_s(static_cast<float>(dt));
        flow_pub.publish(flow);
        if (!nan_sent && nan_flow_at >= 0 && elapsed >= nan_flow_at) {
          nan_sent = true;
          flow.seq(flow_seq++);
          flow.flow_x_px(std::nanf(""));
          flow_pub.publish(flow);  // malformed
          flow.flow_x_px(0.f);
          flow.source_stamp_ns(stamp - 1'000'000);
          flow_pub.publish(flow);  // out of order
        }
      }
      if (!armed_sent && elapsed >= arm_at) {
        armed_sent = true;
        send_command(msg::CMD_ARM);
      }
      if (!engaged_sent && elapsed >= engage_at) {
        engaged_sent = true;
        send_command(msg::CMD_ENGAGE);
      }
      if (elapsed >= next_ref_s && elapsed < ref_until) {
        next_ref_s += 0.1;
        msg::VelocityReference r;
        r.seq(++ref_seq);
        r.stamp_ns(runtime::realtime_ns());
        r.v_B_m_s({ref_vx, ref_vy, 0.0});
        r.ttl_s(ttl);
        r.issuer("controller_test_inputs");
        ref_pub.publish(r);
      }
    });
    return node.spin();
  });
}
