// The whole stack in closed loop, each part its own process: simulator -> EdgeFlow ->
// controller -> simulator, flown by a ground-station script. The test listens to the topics
// and checks that the vehicle follows the references, that the EdgeFlow-based estimate agrees
// with the simulator's truth, and that a dead ground station makes the vehicle hover.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <fstream>

#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace edgeflight {
namespace {

struct TruthSample {
  std::uint64_t t_ns;
  double vx, vy;
};

TEST(EndToEnd, ClosedLoopVelocityControlOnSimulatedCamera) {
  const int dom = testsupport::unique_domain(90);
  const std::string d = std::to_string(dom);
  const std::string script = "/tmp/ef_e2e_script_" + d + ".yaml";
  {
    std::ofstream f(script);
    f << "name: e2e\nsteps:\n"
         "  - {t: 0, command: arm}\n"
         "  - {t: 1, command: engage}\n"
         "  - {t: 1, velocity: [0.0, 0.0]}\n"
         "  - {t: 4, velocity: [0.0, 0.3]}\n"     // sideways
         "  - {t: 10, velocity: [0.0, 0.0]}\n"
         "  - {t: 13, velocity: [-0.25, 0.0]}\n"  // backward
         "  - {t: 19, velocity: [0.0, 0.0]}\n";
  }
  runtime::NodeOptions o;
  o.name = "e2e_observer";
  o.domain_id = dom;
  o.heartbeat_period_s = 0;
  runtime::Node node(o);
  std::vector<TruthSample> truth;
  std::vector<msg::VelocityEstimate> estimates;
  std::vector<msg::VelocityReference> refs;
  msg::ControllerStatus status;
  bool have_status = false;
  node.subscribe<msg::GroundTruth>(node.topic(runtime::topic::kGroundTruth), runtime::QosPreset::kSensor,
                                   [&](const msg::GroundTruth& g, const runtime::SampleMeta&) {
    truth.push_back({g.stamp_ns(), g.v_B_m_s()[0], g.v_B_m_s()[1]});
  });
  node.subscribe<msg::VelocityEstimate>(node.topic(runtime::topic::kVelocity), runtime::QosPreset::kSensor,
                                        [&](const msg::VelocityEstimate& v, const runtime::SampleMeta&) { estimates.push_back(v); });
  node.subscribe<msg::VelocityReference>(node.topic(runtime::topic::kVelocityReference), runtime::QosPreset::kCommand,
                                         [&](const msg::VelocityReference& r, const runtime::SampleMeta&) { refs.push_back(r); });
  node.subscribe<msg::ControllerStatus>(node.topic(runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                        [&](const msg::ControllerStatus& s, const runtime::SampleMeta&) {
    status = s;
    have_status = true;
  });

  testsupport::Process sim({testsupport::bin("hw_bridge"), "sim", "--domain", d, "--seed", "7"});
  testsupport::Process flow({testsupport::bin("edgeflow_service"), "--domain", d});
  testsupport::Process ctrl({testsupport::bin("controller_service"), "--domain", d});
  node.executor().spin_for(2'000'000'000);
  testsupport::Process gs({testsupport::bin("ground_console"), "--script", script, "--headless", "--domain", d});
  for (int i = 0; i < 400 && gs.running(); ++i) node.executor().spin_for(100'000'000);
  ASSERT_EQ(gs.wait(1), 0) << gs.out() << gs.err();
  EXPECT_EQ(status.mode(), msg::MODE_VELOCITY) << "mode while the ground station was alive";

  // The console is gone: its references expire and the controller must hover.
  node.executor().spin_for(2'000'000'000);
  ASSERT_TRUE(have_status);
  EXPECT_EQ(status.mode(), msg::MODE_HOVER) << "failsafe reason " << static_cast<int>(status.failsafe_reason());

  for (auto* p : {&sim, &flow, &ctrl}) {
    p->signal(SIGTERM);
    EXPECT_EQ(p->wait(20), 0) << p->err();
  }
  ASSERT_GT(truth.size(), 1000u);
  ASSERT_GT(estimates.size(), 300u);
  ASSERT_FALSE(refs.empty());

  auto truth_at = [&](std::uint64_t t_ns, double& vx, double& vy) {
    auto it = std::lower_bound(truth.begin(), truth.end(), t_ns,
                               [](const TruthSample& s, std::uint64_t t) { return s.t_ns < t; });
    if (it == truth.end() || it == truth.begin()) return false;
    vx = it->vx;
    vy = it->vy;
    return true;
  };
  // Estimate vs truth at the frame's stamp.
  double se = 0;
  int n = 0;
  for (const auto& e : estimates) {
    double vx, vy;
    if (!e.valid() || !truth_at(e.source_stamp_ns(), vx, vy)) continue;
    se += std::pow(e.v_B_m_s()[0] - vx, 2) + std::pow(e.v_B_m_s()[1] - vy, 2);
    ++n;
  }
  ASSERT_GT(n, 300);
  const double rms = std::sqrt(se / (2.0 * n));
  EXPECT_LT(rms, 0.08) << "velocity estimate vs simulator truth, RMS per axis [m/s]";

  // Tracking: in the second half of each step the true velocity is near the reference.
  const std::uint64_t t0 = refs.front().stamp_ns();
  auto mean_truth = [&](double from_s, double to_s, double& vx, double& vy) {
    double sx = 0, sy = 0;
    int k = 0;
    for (const auto& s : truth) {
      const double t = (static_cast<double>(s.t_ns) - static_cast<double>(t0)) * 1e-9;
      if (t >= from_s && t <= to_s) {
        sx += s.vx;
        sy += s.vy;
        ++k;
      }
    }
    vx = k ? sx / k : NAN;
    vy = k ? sy / k : NAN;
  };
  double vx, vy;
  mean_truth(6.5, 9.5, vx, vy);  // references start ~1 s into the script
  EXPECT_NEAR(vy, 0.3, 0.07);
  EXPECT_NEAR(vx, 0.0, 0.07);
  mean_truth(15.5, 18.5, vx, vy);
  EXPECT_NEAR(vx, -0.25, 0.07);
  EXPECT_NEAR(vy, 0.0, 0.07);
  std::remove(script.c_str());
}

}  // namespace
}  // namespace edgeflight
