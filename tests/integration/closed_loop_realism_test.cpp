// The closed loop on the simulator's default model (the realistic one: no --config, so the config
// structs' defaults), every part its own process (hw_bridge sim, edgeflow_service,
// controller_service, a ground_console script) over real DDS (domains 1..9 belong to this binary;
// 0, the default domain, stays free for whatever runs beside the tests).
//   - 60 s of zero velocity references at 1 m: the true position stays within 0.5 m of where the
//     zero references began (the estimate's drift is what moves it);
//   - the same seed and script flown with the controller's de-rotation on and off: with the
//     rotation left in the flow, the raw per-frame velocity is measurably worse against the truth.
// Killing edgeflow_service on this model is failsafe_test's (it runs the default model too).
// Each test prints what it measured.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;

namespace {

// De-rotation off must make the raw velocity's MSE (x + y) at least this many times that with it
// on, same seed and script. Measured on the default model, two runs: 0.0007-0.0008 on, 2.1-2.2 off (m/s)^2 (the
// rotation left in the flow feeds back through the loop and the vehicle rocks); 10 leaves room
// for a noisier sensor model raising the de-rotated error a hundredfold.
constexpr double kDerotationFactor = 10.0;

struct Truth {
  std::uint64_t stamp_ns;
  double p_W_m[2];
  double v_B_m_s[2];
  double height_m;
};

// One flight of `script` on the default simulator with `controller_yaml` as the controller's
// --config; everything the topics carried is kept.
class Flight {
 public:
  Flight(int domain, const std::string& script, const std::string& controller_yaml) : d_(std::to_string(domain)) {
    runtime::NodeOptions o;
    o.name = "realism_observer";
    o.domain_id = domain;
    o.heartbeat_period_s = 0;
    node_ = std::make_unique<runtime::Node>(o);
    node_->subscribe<msg::GroundTruth>(node_->topic(runtime::topic::kGroundTruth), runtime::QosPreset::kSensor,
                                       [this](const msg::GroundTruth& g, const runtime::SampleMeta&) {
      truth.push_back({g.stamp_ns(), {g.p_W_m()[0], g.p_W_m()[1]}, {g.v_B_m_s()[0], g.v_B_m_s()[1]}, g.height_m()});
    });
    node_->subscribe<msg::VelocityEstimate>(node_->topic(runtime::topic::kVelocity), runtime::QosPreset::kSensor,
                                            [this](const msg::VelocityEstimate& v, const runtime::SampleMeta&) {
      estimates.push_back(v);
    });
    node_->subscribe<msg::ControllerStatus>(node_->topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                            [this](const msg::ControllerStatus& s, const runtime::SampleMeta&) {
      mode = s.mode();
      if (s.mode() == msg::MODE_FAILSAFE) ++failsafe_statuses;
    });
    const std::string cfg = ts::write_temp_file("realism_ctrl_" + d_ + ".yaml", controller_yaml);
    const std::string scr = ts::write_temp_file("realism_script_" + d_ + ".yaml", script);
    sim_ = std::make_unique<ts::Process>(std::vector<std::string>{ts::bin("hw_bridge"), "sim", "--domain", d_, "--seed", "3"});
    flow_ = std::make_unique<ts::Process>(std::vector<std::string>{ts::bin("edgeflow_service"), "--domain", d_});
    ctrl_ = std::make_unique<ts::Process>(
        std::vector<std::string>{ts::bin("controller_service"), "--domain", d_, "--config", cfg});
    spin(2.0);
    console_ = std::make_unique<ts::Process>(
        std::vector<std::string>{ts::bin("ground_console"), "--script", scr, "--headless", "--domain", d_});
  }
  ~Flight() {
    for (auto* p : {console_.get(), ctrl_.get(), flow_.get(), sim_.get()}) {
      if (p == nullptr || !p->running()) continue;
      p->signal(SIGTERM);
      p->wait(20);
    }
  }
  void spin(double s) { node_->executor().spin_for(static_cast<std::uint64_t>(s * 1e9)); }
  // Until the console's script has ended (true) or `timeout_s` passed.
  bool fly(double timeout_s) {
    for (int i = 0; i < static_cast<int>(timeout_s * 10) && console_->running(); ++i) spin(0.1);
    return !console_->running() && console_->wait(1) == 0;
  }
  std::string logs() { return "--- console:\n" + console_->err() + "\n--- controller:\n" + ctrl_->err(); }

  // Truth at `t_ns` (linear between the samples around it, at most 10 ms apart).
  bool truth_at(std::uint64_t t_ns, Truth& out) const {
    auto it = std::lower_bound(truth.begin(), truth.end(), t_ns, [](const Truth& s, std::uint64_t t) { return s.stamp_ns < t; });
    if (it == truth.end() || it == truth.begin()) return false;
    const Truth& b = *it;
    const Truth& a = *(it - 1);
    if (b.stamp_ns - a.stamp_ns > 10'000'000) return false;
    const double w = static_cast<double>(t_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
    out = a;
    for (int k = 0; k < 2; ++k) {
      out.p_W_m[k] += w * (b.p_W_m[k] - a.p_W_m[k]);
      out.v_B_m_s[k] += w * (b.v_B_m_s[k] - a.v_B_m_s[k]);
    }
    return true;
  }
  // Mean squared error per body axis of the raw per-frame velocity (where measured) and of the
  // filtered one (where valid) against the truth at the frame's stamp.
  struct Errors {
    double raw[2] = {0, 0}, filtered[2] = {0, 0};
    int raw_n[2] = {0, 0}, filtered_n = 0;
  };
  Errors errors() const {
    Errors e;
    for (const auto& v : estimates) {
      Truth g;
      if (!truth_at(v.source_stamp_ns(), g)) continue;
      for (int k = 0; k < 2; ++k) {
        if (v.raw_measured_B()[static_cast<std::size_t>(k)]) {
          e.raw[k] += std::pow(v.v_raw_B_m_s()[static_cast<std::size_t>(k)] - g.v_B_m_s[k], 2);
          ++e.raw_n[k];
        }
        if (v.valid()) e.filtered[k] += std::pow(v.v_B_m_s()[static_cast<std::size_t>(k)] - g.v_B_m_s[k], 2);
      }
      if (v.valid()) ++e.filtered_n;
    }
    for (int k = 0; k < 2; ++k) {
      e.raw[k] /= std::max(e.raw_n[k], 1);
      e.filtered[k] /= std::max(e.filtered_n, 1);
    }
    return e;
  }

  std::vector<Truth> truth;  // in stamp order (one simulator publishes them in order)
  std::vector<msg::VelocityEstimate> estimates;
  msg::FlightMode mode = msg::MODE_DISARMED;
  int failsafe_statuses = 0;

 private:
  std::string d_;
  std::unique_ptr<runtime::Node> node_;
  std::unique_ptr<ts::Process> sim_, flow_, ctrl_, console_;
};

TEST(ClosedLoopRealism, HoldsPositionOverSixtySecondsOfZeroReferences) {
  // ARM takes off from the floor to 1 m; engaged with zero references from t = 3 s to 70 s.
  Flight f(ts::unique_domain(1),
           "steps:\n  - {t: 0, command: arm}\n  - {t: 3, command: engage}\n  - {t: 3, velocity: [0.0, 0.0]}\n"
           "  - {t: 70, velocity: [0.0, 0.0]}\n",
           "controller: {}\n");
  ASSERT_TRUE(f.fly(120)) << f.logs();
  ASSERT_GT(f.truth.size(), 30000u);
  // The window: 60 s from 3 s after the vehicle first passed 0.8 m (by then engaged).
  std::uint64_t airborne = 0;
  for (const auto& t : f.truth) {
    if (t.height_m > 0.8) {
      airborne = t.stamp_ns;
      break;
    }
  }
  ASSERT_NE(airborne, 0u) << "never took off";
  const std::uint64_t from = airborne + 3'000'000'000ull, to = from + 60'000'000'000ull;
  // The first truth at or after `from` (best-effort samples may be missing around it).
  const auto first = std::lower_bound(f.truth.begin(), f.truth.end(), from,
                                      [](const Truth& s, std::uint64_t t) { return s.stamp_ns < t; });
  ASSERT_NE(first, f.truth.end());
  const Truth start = *first;
  ASSERT_GE(f.truth.back().stamp_ns, to) << "the flight ended before 60 s of zero references";
  double worst = 0, low = INFINITY;
  for (const auto& t : f.truth) {
    if (t.stamp_ns < from || t.stamp_ns > to) continue;
    worst = std::max(worst, std::hypot(t.p_W_m[0] - start.p_W_m[0], t.p_W_m[1] - start.p_W_m[1]));
    low = std::min(low, t.height_m);
  }
  EXPECT_LT(worst, 0.5) << "drifted from where the zero references began [m]";
  EXPECT_GT(low, 0.5) << "sank while hovering";
  EXPECT_EQ(f.failsafe_statuses, 0);
  const auto e = f.errors();
  std::printf("60 s of zero references: largest distance from the start %.3f m, lowest height %.2f m; "
              "raw velocity MSE %.5f / %.5f, filtered %.5f / %.5f (m/s)^2 (x / y)\n",
              worst, low, e.raw[0], e.raw[1], e.filtered[0], e.filtered[1]);
}

TEST(ClosedLoopRealism, DerotationOffIsMeasurablyWorse) {
  // Sideways and forward/back steps: each acceleration tilts the vehicle, and the rotation shows
  // in the flow unless it is removed.
  const std::string script =
      "steps:\n  - {t: 0, command: arm}\n  - {t: 4, command: engage}\n  - {t: 4, velocity: [0.0, 0.0]}\n"
      "  - {t: 6, velocity: [0.0, 0.3]}\n  - {t: 10, velocity: [0.0, -0.3]}\n  - {t: 14, velocity: [0.3, 0.0]}\n"
      "  - {t: 18, velocity: [-0.3, 0.0]}\n  - {t: 22, velocity: [0.0, 0.0]}\n  - {t: 24, command: hover}\n";
  Flight::Errors on, off;
  {
    Flight f(ts::unique_domain(1), script, "controller:\n  estimator:\n    derotate: true\n");
    ASSERT_TRUE(f.fly(90)) << f.logs();
    on = f.errors();
  }
  {
    Flight f(ts::unique_domain(1), script, "controller:\n  estimator:\n    derotate: false\n");
    ASSERT_TRUE(f.fly(90)) << f.logs();
    off = f.errors();
  }
  for (int k = 0; k < 2; ++k) {
    ASSERT_GT(on.raw_n[k], 300) << "axis " << k;
    ASSERT_GT(off.raw_n[k], 300) << "axis " << k;
  }
  std::printf("de-rotation on: raw velocity MSE %.5f / %.5f, filtered %.5f / %.5f (m/s)^2 (x / y)\n"
              "de-rotation off: raw velocity MSE %.5f / %.5f, filtered %.5f / %.5f (m/s)^2\n",
              on.raw[0], on.raw[1], on.filtered[0], on.filtered[1], off.raw[0], off.raw[1], off.filtered[0],
              off.filtered[1]);
  const double raw_on = on.raw[0] + on.raw[1], raw_off = off.raw[0] + off.raw[1];
  EXPECT_GT(raw_off, kDerotationFactor * raw_on) << "the rotation left in the flow should show in the raw velocity";
}

}  // namespace
