// console_fake_vehicle: a stand-in vehicle for the console's integration tests. It publishes
// heartbeats (through the node), ControllerStatus, VelocityEstimate and EdgeFlowResult (and
// GroundTruth with --truth), follows commands with a small mode machine, acknowledges every
// command in last_command_seq (with its issuer; TAKE_CONTROL sets the holder, nothing is
// refused: authority is the real controller's, tested in tests/integration/authority_test.cpp), and prints on stdout, one line each, what it receives:
//   CMD seq=N kind=ARM issuer=...       every command (DUP for a repeated seq)
//   REF seq=N vx=+0.10 vy=+0.00 ttl=0.50 when the reference value changes (not every resend)
//   REF_EXPIRED last_seq=N               no reference within its time-to-live
//   REF_RESUMED seq=N                    references again after an expiry
//   REF_STALE seq=N                      a reference not newer than the last one (ignored)
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <limits>

#include "edgeflight/runtime/app.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"

namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;

namespace {

struct Options {
  runtime::CommonOptions common;
  bool truth = false;
  double height_m = 1.0;
};

const char* kind_name(msg::CommandKind k) {
  switch (k) {
    case msg::CMD_ARM: return "ARM";
    case msg::CMD_DISARM: return "DISARM";
    case msg::CMD_ENGAGE: return "ENGAGE";
    case msg::CMD_HOVER: return "HOVER";
    case msg::CMD_LAND: return "LAND";
    case msg::CMD_TAKE_CONTROL: return "TAKE_CONTROL";
    case msg::CMD_KILL: return "KILL";
  }
  return "?";
}

void say(const char* line) {
  std::fputs(line, stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

int run(const Options& o) {
  runtime::Node node(runtime::node_options(o.common, "console_fake_vehicle"));
  auto& status_pub = node.advertise<msg::ControllerStatus>(node.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState);
  auto& vel_pub = node.advertise<msg::VelocityEstimate>(node.topic(runtime::topic::kVelocity), runtime::QosPreset::kSensor);
  auto& flow_pub = node.advertise<msg::EdgeFlowResult>(node.topic(runtime::topic::kFlow), runtime::QosPreset::kSensor);
  runtime::Publisher<msg::GroundTruth>* truth_pub = nullptr;
  if (o.truth) truth_pub = &node.advertise<msg::GroundTruth>(node.topic(runtime::topic::kGroundTruth), runtime::QosPreset::kSensor);

  msg::FlightMode mode = msg::MODE_DISARMED;
  msg::FailsafeReason reason = msg::FAILSAFE_NONE;
  std::uint32_t ack = 0;
  std::string ack_issuer, holder;
  double ref[2] = {0.0, 0.0};
  double printed_ref[2] = {NAN, NAN};
  double v[2] = {0.0, 0.0};
  std::uint64_t last_ref_ns = 0;
  double ttl_s = 0.0;
  std::uint32_t last_ref_seq = 0;
  std::uint64_t last_ref_stamp_ns = 0;
  bool have_ref = false;
  bool expired = false;
  std::uint32_t status_seq = 0, vel_seq = 0, flow_seq = 0;
  char line[256];

  auto publish_status = [&] {
    msg::ControllerStatus s;
    s.stamp_ns(runtime::realtime_ns());
    s.seq(++status_seq);
    s.mode(mode);
    s.failsafe_reason(reason);
    s.flow_age_s(0.02);
    s.imu_age_s(0.002);
    s.reference_age_s(have_ref ? static_cast<double>(runtime::monotonic_ns() - last_ref_ns) * 1e-9
                               : std::numeric_limits<double>::infinity());
    s.last_command_seq(ack);
    s.last_command_issuer(ack_issuer);
    s.last_command_result(msg::RESULT_ACCEPTED);
    s.control_holder(holder);
    const bool tracking = mode == msg::MODE_VELOCITY;
    s.v_ref_B_m_s({tracking ? ref[0] : 0.0, tracking ? ref[1] : 0.0, 0.0});
    status_pub.publish(s);
  };

  node.subscribe<msg::Command>(node.topic(runtime::topic::kCommand), runtime::QosPreset::kCommand,
                               [&](const msg::Command& c, const runtime::SampleMeta&) {
    ++node.counters().received;
    if (c.seq() <= ack) {
      std::snprintf(line, sizeof line, "CMD seq=%u kind=%s DUP", c.seq(), kind_name(c.kind()));
      say(line);
      publish_status();  // the acknowledgement may have been missed
      return;
    }
    std::snprintf(line, sizeof line, "CMD seq=%u kind=%s issuer=%s", c.seq(), kind_name(c.kind()), c.issuer().c_str());
    say(line);
    ack = c.seq();
    ack_issuer = c.issuer().to_string();
    const bool armed = mode != msg::MODE_DISARMED;
    switch (c.kind()) {
      case msg::CMD_ARM: if (!armed) mode = msg::MODE_ARMED; break;
      case msg::CMD_DISARM: mode = msg::MODE_DISARMED; break;
      case msg::CMD_ENGAGE: if (armed) mode = msg::MODE_VELOCITY; break;
      case msg::CMD_HOVER: if (armed) mode = msg::MODE_HOVER; break;
      case msg::CMD_LAND: if (armed) mode = msg::MODE_LANDING; break;
      case msg::CMD_TAKE_CONTROL: holder = c.issuer().to_string(); break;
      case msg::CMD_KILL: mode = msg::MODE_DISARMED; break;
    }
    reason = msg::FAILSAFE_NONE;
    publish_status();
  });

  node.subscribe<msg::VelocityReference>(node.topic(runtime::topic::kVelocityReference), runtime::QosPreset::kCommand,
                                         [&](const msg::VelocityReference& r, const runtime::SampleMeta&) {
    ++node.counters().received;
    // Like the controller, a reference stamped no later than the last one is stale (a late
    // re-delivery from a writer that is gone) and is not a new reference.
    if (have_ref && r.stamp_ns() <= last_ref_stamp_ns) {
      std::snprintf(line, sizeof line, "REF_STALE seq=%u", r.seq());
      say(line);
      return;
    }
    last_ref_stamp_ns = r.stamp_ns();
    ref[0] = r.v_B_m_s()[0];
    ref[1] = r.v_B_m_s()[1];
    ttl_s = r.ttl_s();
    last_ref_ns = runtime::monotonic_ns();
    last_ref_seq = r.seq();
    have_ref = true;
    if (expired) {
      expired = false;
      std::snprintf(line, sizeof line, "REF_RESUMED seq=%u", r.seq());
      say(line);
    }
    if (ref[0] != printed_ref[0] || ref[1] != printed_ref[1]) {
      printed_ref[0] = ref[0];
      printed_ref[1] = ref[1];
      std::snprintf(line, sizeof line, "REF seq=%u vx=%+.2f vy=%+.2f ttl=%.2f", r.seq(), ref[0], ref[1], ttl_s);
      say(line);
    }
  });

  // 25 Hz: the "flight": expiry check, first-order velocity response, outputs.
  std::uint64_t tick = 0;
  node.executor().add_timer(40'000'000, [&] {
    const std::uint64_t now = runtime::monotonic_ns();
    if (have_ref && !expired && static_cast<double>(now - last_ref_ns) * 1e-9 > ttl_s) {
      expired = true;
      std::snprintf(line, sizeof line, "REF_EXPIRED last_seq=%u", last_ref_seq);
      say(line);
      if (mode == msg::MODE_VELOCITY) {
        mode = msg::MODE_HOVER;  // what the real controller is meant to do when references lapse
        reason = msg::FAILSAFE_REFERENCE_STALE;
      }
    }
    const bool tracking = mode == msg::MODE_VELOCITY && !expired;
    for (int i = 0; i < 2; ++i) v[i] += ((tracking ? ref[i] : 0.0) - v[i]) * 0.04 / 0.3;
    msg::VelocityEstimate e;
    e.stamp_ns(runtime::realtime_ns());
    e.seq(++vel_seq);
    e.source_stamp_ns(e.stamp_ns());
    e.v_B_m_s({v[0], v[1], 0.0});
    e.v_raw_B_m_s({v[0], v[1], 0.0});
    e.height_m(o.height_m);
    e.quality(0.8f);
    e.valid(true);
    vel_pub.publish(e);
    msg::EdgeFlowResult f;
    f.stamp_ns(e.stamp_ns());
    f.seq(++flow_seq);
    f.height_m(static_cast<float>(o.height_m));
    f.height_valid(true);
    f.quality_x(0.81f);
    f.quality_y(0.72f);
    f.horizon_x(2);
    f.horizon_y(3);
    flow_pub.publish(f);
    if (truth_pub != nullptr) {
      msg::GroundTruth g;
      g.stamp_ns(e.stamp_ns());
      g.v_B_m_s({v[0] + 0.01, v[1] - 0.01, 0.0});
      g.height_m(o.height_m);
      g.velocity_valid(true);
      truth_pub->publish(g);
    }
    if (++tick % 3 == 0) publish_status();
  });
  publish_status();
  node.set_state(runtime::NodeState::kActive);
  say("FAKE_VEHICLE_READY");
  return node.spin();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"console_fake_vehicle: stand-in vehicle for ground_station tests"};
  Options o;
  runtime::add_common_options(app, o.common, false);
  app.add_flag("--truth", o.truth, "also publish GroundTruth");
  app.add_option("--height", o.height_m, "height to report [m]");
  return runtime::run_main("console_fake_vehicle", argc, argv, app, o.common, [&] { return run(o); });
}
