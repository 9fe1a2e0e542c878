// edgeflow_service as a real process: good frames give flow and stereo height; malformed frames,
// stale stamps, NaN IMU samples and a size change are counted in its heartbeat and logged, and
// never crash it or produce NaN.
#include <gtest/gtest.h>
#include <signal.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/testsupport/process.hpp"

namespace ts = edgeflight::testsupport;
namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;

namespace {

// The test's own participant: it only listens (no heartbeat of its own).
runtime::NodeOptions observer_options(int domain) {
  runtime::NodeOptions o;
  o.name = "test_observer";
  o.domain_id = domain;
  o.heartbeat_period_s = 0;
  return o;
}

TEST(EdgeFlowService, CountsBadInputAndKeepsWorking) {
  const int dom = ts::unique_domain(30);
  ts::Process service({ts::bin("edgeflow_service"), "--domain", std::to_string(dom)});

  runtime::Node node(observer_options(dom));
  std::vector<msg::EdgeFlowResult> results;
  msg::Heartbeat last_hb;
  bool have_hb = false;
  node.subscribe<msg::EdgeFlowResult>(node.topic(runtime::topic::kFlow), runtime::QosPreset::kSensor,
                                      [&](const msg::EdgeFlowResult& r, const runtime::SampleMeta&) { results.push_back(r); });
  node.subscribe<msg::Heartbeat>(std::string(runtime::topic::kHeartbeat), runtime::QosPreset::kState,
                                 [&](const msg::Heartbeat& h, const runtime::SampleMeta&) {
    if (h.node() == "edgeflow_service") {
      last_hb = h;
      have_hb = true;
    }
  });

  ts::Process script({ts::bin("ef_testnode"), "frame-script", "--domain", std::to_string(dom)});
  for (int i = 0; i < 600 && script.running(); ++i) node.executor().spin_for(100'000'000);
  ASSERT_EQ(script.wait(1), 0) << script.err();
  node.executor().spin_for(2'500'000'000);  // the next heartbeats carry the final counters
  ASSERT_TRUE(service.running()) << service.err();

  // Which frames were good, from the script's own log.
  std::map<std::uint32_t, std::string> kinds;
  std::istringstream lines(script.out());
  std::string line;
  while (std::getline(lines, line)) {
    unsigned seq = 0;
    char kind[32] = {};
    if (std::sscanf(line.c_str(), "sent seq=%u kind=%31s", &seq, kind) == 2) kinds[seq] = kind;
  }
  ASSERT_EQ(kinds.size(), 21u) << script.out();

  // 6 + 5 good 128x96 frames (the first has no predecessor), then 5 at 64x48 (size change: reset).
  EXPECT_EQ(results.size(), 14u);
  int checked = 0;
  for (const auto& r : results) {
    const std::string& kind = kinds[r.source_seq()];
    EXPECT_TRUE(kind == "good" || kind == "good_small") << "result for a " << kind << " frame";
    for (float v : {r.flow_x_px(), r.flow_y_px(), r.div_x(), r.div_y(), r.height_m(), r.quality_x(), r.quality_y(),
                    r.compute_us(), r.disparity_px()}) {
      EXPECT_TRUE(std::isfinite(v));
    }
    if (r.source_seq() >= 1 && r.source_seq() <= 5) {  // consecutive good frames, 1 px/frame toward -x
      EXPECT_NEAR(r.flow_x_px(), -1.0, 0.15) << "seq " << r.source_seq();
      EXPECT_NEAR(r.flow_y_px(), 0.0, 0.15) << "seq " << r.source_seq();
      EXPECT_TRUE(r.height_valid());
      EXPECT_NEAR(r.disparity_px(), 6.0, 0.3);
      EXPECT_LE(r.horizon_x(), 2);  // ceil(1 / 0.99) = 2 is as right as 1
      ++checked;
    }
  }
  EXPECT_EQ(checked, 5);

  ASSERT_TRUE(have_hb);
  // bad_length, zero_size, oversized, bad_right_length frames + one NaN gyro sample.
  EXPECT_EQ(last_hb.malformed(), 5u);
  EXPECT_EQ(last_hb.dropped(), 1u);    // the frame with a stale stamp
  EXPECT_EQ(last_hb.received(), 16u);  // good frames accepted

  service.signal(SIGTERM);
  EXPECT_EQ(service.wait(20), 0);
  const std::string err = service.err();
  EXPECT_NE(err.find("left image has 12287 bytes, expected 12288"), std::string::npos) << err;
  EXPECT_NE(err.find("exceed the configured maximum"), std::string::npos) << err;
  EXPECT_NE(err.find("not after the previous frame"), std::string::npos) << err;
  EXPECT_NE(err.find("frame size changed from 128x96 to 64x48"), std::string::npos) << err;
  EXPECT_NE(err.find("IMU sample seq 24 rejected: non_finite"), std::string::npos) << err;
}

// One run of `ef_testnode imu-lag-script` against a fresh service: results by frame seq, when
// each arrived and when its frame was sent (both CLOCK_MONOTONIC, one host), and the last heartbeat.
struct LagRun {
  std::map<std::uint32_t, msg::EdgeFlowResult> results;
  std::map<std::uint32_t, std::uint64_t> received_ns, sent_ns;
  std::string detail;
};

LagRun run_imu_lag_script(double lag_ms, int frames) {
  LagRun run;
  const int dom = ts::unique_domain(30);
  ts::Process service({ts::bin("edgeflow_service"), "--domain", std::to_string(dom), "--log-level", "warn"});
  runtime::Node node(observer_options(dom));
  node.subscribe<msg::EdgeFlowResult>(node.topic(runtime::topic::kFlow), runtime::QosPreset::kSensor,
                                      [&](const msg::EdgeFlowResult& r, const runtime::SampleMeta&) {
    run.results[r.source_seq()] = r;
    run.received_ns[r.source_seq()] = runtime::monotonic_ns();
  });
  node.subscribe<msg::Heartbeat>(std::string(runtime::topic::kHeartbeat), runtime::QosPreset::kState,
                                 [&](const msg::Heartbeat& h, const runtime::SampleMeta&) {
    if (h.node() == "edgeflow_service") run.detail = h.detail();
  });
  ts::Process script({ts::bin("ef_testnode"), "imu-lag-script", "--domain", std::to_string(dom), "--count",
                      std::to_string(frames), "--imu-lag-ms", std::to_string(lag_ms)});
  for (int i = 0; i < 600 && script.running(); ++i) node.executor().spin_for(100'000'000);
  EXPECT_EQ(script.wait(1), 0) << script.err();
  node.executor().spin_for(1'500'000'000);  // the next heartbeat carries the final counters
  std::istringstream lines(script.out());
  std::string line;
  while (std::getline(lines, line)) {
    unsigned seq = 0;
    unsigned long long mono = 0;
    if (std::sscanf(line.c_str(), "sent seq=%u mono_ns=%llu", &seq, &mono) == 2) run.sent_ns[seq] = mono;
  }
  service.signal(SIGTERM);
  EXPECT_EQ(service.wait(20), 0) << service.err();
  return run;
}

// Frames wait for IMU samples that come late (here 60 ms after their stamps), so the lag changes
// nothing in the results, the gyro search offsets and the published rotation included; the
// rotation is the gyro over each axis's exact horizon; when the IMU stops, frames go on without
// de-rotation after a bounded wait instead of piling up.
TEST(EdgeFlowService, LateImuChangesNoResultAndADeadImuHoldsFramesBriefly) {
  constexpr int kFrames = 40;  // the IMU stops after frame 25
  // Frames are best-effort: on a loaded machine a run now and then loses one before the service
  // takes it (its heartbeat then counts fewer frames), and every later result differs because the
  // inputs did. Such a pair compares nothing; it is run again (at most three times).
  const std::string all_frames = "frames " + std::to_string(kFrames) + ",";
  LagRun on_time, late;
  for (int attempt = 0; attempt < 3; ++attempt) {
    on_time = run_imu_lag_script(0.0, kFrames);
    late = run_imu_lag_script(60.0, kFrames);
    std::printf("attempt %d: on time: %s\n           60 ms late: %s\n", attempt + 1, on_time.detail.c_str(),
                late.detail.c_str());
    if (on_time.detail.find(all_frames) == 0 && late.detail.find(all_frames) == 0) break;
  }
  ASSERT_EQ(on_time.detail.find(all_frames), 0u) << on_time.detail;
  ASSERT_EQ(late.detail.find(all_frames), 0u) << late.detail;
  ASSERT_EQ(on_time.sent_ns.size(), static_cast<std::size_t>(kFrames));
  ASSERT_EQ(late.sent_ns.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(on_time.results.size(), static_cast<std::size_t>(kFrames - 1));  // the first frame has no predecessor
  EXPECT_EQ(late.results.size(), static_cast<std::size_t>(kFrames - 1));
  int rotated = 0;
  for (const auto& [seq, a] : on_time.results) {
    auto it = late.results.find(seq);
    ASSERT_NE(it, late.results.end()) << "frame " << seq;
    const auto& b = it->second;
    EXPECT_EQ(a.flow_x_px(), b.flow_x_px()) << seq;
    EXPECT_EQ(a.flow_y_px(), b.flow_y_px()) << seq;
    EXPECT_EQ(a.div_x(), b.div_x()) << seq;
    EXPECT_EQ(a.quality_x(), b.quality_x()) << seq;
    EXPECT_EQ(a.horizon_x(), b.horizon_x()) << seq;
    EXPECT_EQ(a.height_m(), b.height_m()) << seq;
    EXPECT_EQ(a.search_offset_x_px(), b.search_offset_x_px()) << seq;
    EXPECT_EQ(a.search_offset_y_px(), b.search_offset_y_px()) << seq;
    EXPECT_EQ(a.rotation_valid(), b.rotation_valid()) << seq;
    EXPECT_EQ(a.dtheta_x_B_rad(), b.dtheta_x_B_rad()) << seq;
    EXPECT_EQ(a.dtheta_y_B_rad(), b.dtheta_y_B_rad()) << seq;
    EXPECT_EQ(a.w_B_rad_s(), b.w_B_rad_s()) << seq;
    EXPECT_EQ(a.horizon_x_s(), b.horizon_x_s()) << seq;
    if (seq <= 25 && std::hypot(a.search_offset_x_px(), a.search_offset_y_px()) > 0.05f) ++rotated;
  }
  EXPECT_GE(rotated, 23) << "the gyro must move the search centre while the IMU runs";
  // The published rotation is the script's rate integrated over the frames each axis really
  // compared: w = (0.1 + 0.05 sin 7t, 0.03 cos 5t, 0) in closed form, frames 40 ms apart.
  auto roll_pitch = [](double ta, double tb) {
    return std::array<double, 2>{0.1 * (tb - ta) - 0.05 / 7.0 * (std::cos(7.0 * tb) - std::cos(7.0 * ta)),
                                 0.03 / 5.0 * (std::sin(5.0 * tb) - std::sin(5.0 * ta))};
  };
  int with_rotation = 0;
  for (const auto& [seq, a] : on_time.results) {
    if (seq > 25) {
      EXPECT_FALSE(a.rotation_valid()) << "frame " << seq << " is beyond the IMU's last sample";
      continue;
    }
    if (!a.rotation_valid()) continue;
    ++with_rotation;
    const double t = static_cast<double>(a.source_stamp_ns() - 1'000'000'000'000ull) * 1e-9;
    EXPECT_NEAR(a.horizon_x_s(), 0.04 * a.horizon_x(), 1e-9) << seq;
    EXPECT_NEAR(a.horizon_y_s(), 0.04 * a.horizon_y(), 1e-9) << seq;
    const auto over_x = roll_pitch(t - a.horizon_x_s(), t);
    const auto over_y = roll_pitch(t - a.horizon_y_s(), t);
    const auto last = roll_pitch(t - 0.04, t);
    EXPECT_NEAR(a.dtheta_x_B_rad()[0], over_x[0], 1e-6) << seq;
    EXPECT_NEAR(a.dtheta_x_B_rad()[1], over_x[1], 1e-6) << seq;
    EXPECT_NEAR(a.dtheta_y_B_rad()[0], over_y[0], 1e-6) << seq;
    EXPECT_NEAR(a.dtheta_y_B_rad()[1], over_y[1], 1e-6) << seq;
    EXPECT_NEAR(a.w_B_rad_s()[0], last[0] / 0.04, 1e-4) << seq;
    EXPECT_NEAR(a.w_B_rad_s()[1], last[1] / 0.04, 1e-4) << seq;
  }
  EXPECT_GE(with_rotation, 24) << "frames 1..25 have the IMU around them";
  // With the IMU gone a frame waits at most gyro.max_wait_s (0.2 s) or until 4 frames queue
  // behind it; 0.5 s leaves room for a loaded machine.
  for (std::uint32_t seq = 27; seq < kFrames; ++seq) {
    ASSERT_TRUE(late.received_ns.count(seq) && late.sent_ns.count(seq)) << seq;
    EXPECT_LT(late.received_ns.at(seq) - late.sent_ns.at(seq), 500'000'000u) << "frame " << seq;
  }
  EXPECT_NE(late.detail.find("IMU late 14,"), std::string::npos) << late.detail;  // frames 26..39
  EXPECT_NE(on_time.detail.find("IMU late 14,"), std::string::npos) << on_time.detail;
}

TEST(EdgeFlowService, BadConfigIsOneLineError) {
  char path[] = "/tmp/ef_bad_cfg_XXXXXX";
  const int fd = mkstemp(path);
  const std::string text = "edgeflow:\n  half_window: 500\n";
  ASSERT_EQ(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fd);
  std::string out, err;
  int rc = ts::run({ts::bin("edgeflow_service"), "--config", path}, 20, &out, &err);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(err.find("half_window"), std::string::npos) << err;
  EXPECT_NE(err.find("500"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;

  std::FILE* f = std::fopen(path, "w");
  std::fputs("edgeflow:\n  half_windoww: 5\n", f);
  std::fclose(f);
  rc = ts::run({ts::bin("edgeflow_service"), "--config", path}, 20, &out, &err);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(err.find("unknown key(s): edgeflow.half_windoww"), std::string::npos) << err;
  unlink(path);
}

// --board FILE (efctl calibrate stereo's file) is a layer over the defaults and --config: its
// disparity offset is in the configuration in force and in the published disparity; a bad file
// is one line and exit 1.
TEST(EdgeFlowService, BoardFileSetsTheDisparityOffset) {
  const std::string path = "/tmp/ef_board_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << "board: {name: test, source: synthetic}\nedgeflow: {disparity_offset_px: 2.0}\n";
  std::string out, err;
  ASSERT_EQ(ts::run({ts::bin("edgeflow_service"), "--board", path, "--print-config"}, 20, &out, &err), 0) << err;
  EXPECT_NE(out.find("  disparity_offset_px: 2.0  #"), std::string::npos) << out;
  EXPECT_EQ(out.find("\nboard:"), std::string::npos) << out;  // metadata, not configuration

  const int dom = ts::unique_domain(30);
  ts::Process service({ts::bin("edgeflow_service"), "--domain", std::to_string(dom), "--board", path});
  runtime::Node node(observer_options(dom));
  std::vector<msg::EdgeFlowResult> results;
  node.subscribe<msg::EdgeFlowResult>(node.topic(runtime::topic::kFlow), runtime::QosPreset::kSensor,
                                      [&](const msg::EdgeFlowResult& r, const runtime::SampleMeta&) { results.push_back(r); });
  ts::Process script({ts::bin("ef_testnode"), "frame-script", "--domain", std::to_string(dom)});
  for (int i = 0; i < 600 && script.running(); ++i) node.executor().spin_for(100'000'000);
  ASSERT_EQ(script.wait(1), 0) << script.err();
  node.executor().spin_for(500'000'000);
  int checked = 0;
  for (const auto& r : results) {
    if (r.source_seq() < 1 || r.source_seq() > 5) continue;  // the consecutive good frames (raw disparity 6 px)
    EXPECT_TRUE(r.height_valid());
    EXPECT_NEAR(r.disparity_px(), 4.0, 0.3) << "seq " << r.source_seq();
    ++checked;
  }
  EXPECT_EQ(checked, 5);
  service.signal(SIGTERM);
  EXPECT_EQ(service.wait(20), 0);
  EXPECT_NE(service.err().find("board 'test' from"), std::string::npos) << service.err();

  std::ofstream(path) << "board: {name: test}\nedgeflow: {disparity_offset_px: 2.0}\nnode: {use_gyro: false}\n";
  EXPECT_EQ(ts::run({ts::bin("edgeflow_service"), "--board", path}, 20, &out, &err), 1);
  EXPECT_NE(err.find("unknown key(s): node"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  std::remove(path.c_str());
}

}  // namespace
