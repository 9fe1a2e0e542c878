#include "edgeflight/console/render.hpp"

#include <gtest/gtest.h>

namespace edgeflight::console {
namespace {

constexpr std::uint64_t kMs = 1'000'000ull;

TEST(Plot, DrawsEstimateReferenceAndZeroLine) {
  VelocityHistory h(100);
  for (int i = 0; i < 10; ++i) {
    HistoryPoint p;
    p.est_valid = true;
    p.est[1] = 0.5;
    p.ref_valid = true;
    p.ref[1] = -0.5;
    h.push(p);
  }
  const auto rows = render_plot(h, 1, 20, 5);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].substr(0, 7), "+0.50 |");
  EXPECT_EQ(rows[0].substr(7, 10), "**********");
  EXPECT_EQ(rows[2].substr(7, 20), std::string(20, '-'));
  EXPECT_EQ(rows[4].substr(7, 10), "==========");
  EXPECT_EQ(rows[4].substr(0, 7), "-0.50 |");
  for (const auto& r : rows) EXPECT_EQ(r.size(), 27u);
}

TEST(Plot, RangeGrowsToFitAndShowsOnlyTheNewestPoints) {
  VelocityHistory h(100);
  for (int i = 0; i < 30; ++i) {
    HistoryPoint p;
    p.truth_valid = true;
    p.truth[0] = i < 25 ? 0.0 : 0.8;  // only the newest 5 are large
    h.push(p);
  }
  const auto rows = render_plot(h, 0, 5, 9);
  EXPECT_EQ(rows[0].substr(0, 7), "+1.00 |");
  EXPECT_EQ(rows[1].substr(7), "ooooo");  // 0.8 of +-1.0 over 9 rows -> row 1
}

TEST(Render, TelemetryLineAndPanelShowTheVehicle) {
  ConsoleConfig cfg;
  cfg.vehicle = "v1";
  std::uint64_t t = 1000 * kMs;
  Console c(cfg, t);
  HeartbeatSample hb;
  hb.vehicle = "v1";
  hb.node = "controller_service";
  c.on_heartbeat(hb, t);
  StatusSample s;
  s.mode = FlightMode::kVelocity;
  s.failsafe = FailsafeReason::kNone;
  s.v_ref_B_m_s[1] = 0.3;
  s.last_command_seq = 4;
  c.on_status("v1", s, t);
  VelocitySample v;
  v.valid = true;
  v.v_B_m_s[0] = 0.1;
  v.v_B_m_s[1] = -0.2;
  v.height_m = 1.25;
  c.on_velocity("v1", v, t);
  const VehicleState& vs = *c.fleet().find("v1");
  const std::string line = telemetry_line(c, vs, t + 100 * kMs);
  EXPECT_NE(line.find("v1 mode=VELOCITY failsafe=NONE v_est=+0.10,-0.20 v_ref=+0.00,+0.30 v_gt=- height=1.25"),
            std::string::npos)
      << line;
  EXPECT_NE(line.find("link=OK ack=4"), std::string::npos) << line;
  // The vehicle's reference is only shown while its status is fresh.
  EXPECT_NE(telemetry_line(c, vs, t + 5000 * kMs).find("v_ref=- "), std::string::npos);

  std::string all;
  for (const auto& l : render_panel(c, vs, t, 120)) {
    EXPECT_LE(l.text.size(), 120u);
    all += l.text + "\n";
  }
  EXPECT_NE(all.find("v1   link OK"), std::string::npos) << all;
  EXPECT_NE(all.find("mode VELOCITY"), std::string::npos) << all;
  EXPECT_NE(all.find("last ack #4"), std::string::npos) << all;
  EXPECT_NE(all.find("height 1.25 m"), std::string::npos) << all;
  EXPECT_NE(render_tabs(c, t).find(">[v1 OK]"), std::string::npos);
}

TEST(Render, HelpListsEveryKey) {
  std::string all;
  for (const auto& l : render_help()) all += l + "\n";
  for (const auto& b : key_bindings()) EXPECT_NE(all.find(std::string(b.label)), std::string::npos) << b.label;
}

}  // namespace
}  // namespace edgeflight::console
