// hw_bridge as a real process (domains 40-49): the simulator's streams, determinism and closed-loop
// response to set-points; the dataset player's stamps, order, truth and derived IMU, and
// EdgeFlow on its output equal to `efctl flow` on the same take; V4L2 errors.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "edgeflight/dataset/image_io.hpp"
#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "edgeflight/sim/config.hpp"
#include "edgeflight/testsupport/process.hpp"
#include "edgeflight/testsupport/require_dataset.hpp"

namespace ts = edgeflight::testsupport;
namespace runtime = edgeflight::runtime;
namespace msg = edgeflight::msg;
namespace ds = edgeflight::dataset;
namespace sim = edgeflight::sim;

namespace {

// take3 of the recorded dataset (testsupport::dataset_dir()).
std::string real_take() { return (ts::dataset_dir() / "take3").string(); }

std::unique_ptr<runtime::Node> observer(int domain) {
  runtime::NodeOptions o;
  o.name = "hw_bridge_test_observer";
  o.domain_id = domain;
  o.heartbeat_period_s = 0;
  return std::make_unique<runtime::Node>(o);
}

// Deep reader queues: the test must not lose samples to its own scheduling.
eprosima::fastdds::dds::DataReaderQos deep_sensor(runtime::Node& n) {
  auto q = runtime::reader_qos(runtime::QosPreset::kSensor, n.dds_subscriber());
  q.history().depth = 1000;
  return q;
}

std::uint64_t fnv1a(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  std::uint64_t h = 1469598103934665603ull;
  for (const auto* v : {&a, &b}) {
    for (std::uint8_t x : *v) h = (h ^ x) * 1099511628211ull;
  }
  return h;
}

// Everything one simulator run published, as seen by an in-process reader.
struct SimCapture {
  std::unique_ptr<runtime::Node> node;
  std::map<std::uint32_t, std::uint64_t> frame_hash;  // seq -> content checksum
  std::vector<msg::StereoFrame> frames;               // headers only (images cleared)
  std::vector<msg::ImuSample> imu;
  std::vector<msg::GroundTruth> truth;
  bool both_images = true;

  explicit SimCapture(int domain) : node(observer(domain)) {
    auto& n = *node;
    n.subscribe<msg::StereoFrame>(n.topic(runtime::topic::kStereoFrame), deep_sensor(n),
                                  [this](const msg::StereoFrame& f, const runtime::SampleMeta&) {
      const std::size_t px = static_cast<std::size_t>(f.width_px()) * f.height_px();
      if (f.left().size() != px || f.right().size() != px) both_images = false;
      frame_hash[f.seq()] = fnv1a(f.left(), f.right());
      msg::StereoFrame h = f;
      h.left().clear();
      h.right().clear();
      frames.push_back(h);
    });
    n.subscribe<msg::ImuSample>(n.topic(runtime::topic::kImu), deep_sensor(n),
                                [this](const msg::ImuSample& s, const runtime::SampleMeta&) { imu.push_back(s); });
    n.subscribe<msg::GroundTruth>(n.topic(runtime::topic::kGroundTruth), deep_sensor(n),
                                  [this](const msg::GroundTruth& g, const runtime::SampleMeta&) { truth.push_back(g); });
  }
};

// Spins every node in turn for `seconds`, calling `each` about every 20 ms.
void spin_all(const std::vector<runtime::Node*>& nodes, double seconds, const std::function<void()>& each = {}) {
  const std::uint64_t end = runtime::monotonic_ns() + static_cast<std::uint64_t>(seconds * 1e9);
  while (runtime::monotonic_ns() < end) {
    for (runtime::Node* n : nodes) n->executor().spin_for(10'000'000ull / nodes.size());
    if (each) each();
  }
}

// Waits (spinning) until `pred` or `timeout_s`.
bool spin_until(const std::vector<runtime::Node*>& nodes, double timeout_s, const std::function<bool()>& pred) {
  const std::uint64_t end = runtime::monotonic_ns() + static_cast<std::uint64_t>(timeout_s * 1e9);
  while (runtime::monotonic_ns() < end) {
    if (pred()) return true;
    for (runtime::Node* n : nodes) n->executor().spin_for(10'000'000ull / nodes.size());
  }
  return pred();
}

// The bridge's clock is exact; the camera's realistic timing (stamp error, dropped and repeated
// frames; tested in the simulator core's own tests) would hide it, so the runs that check the
// clock turn only that off.
std::string exact_frame_timing_config() {
  return ts::write_temp_file("exact_timing.yaml",
                             "camera:\n  stamp_jitter_period_fraction: 0.0\n  frame_drop_rate: 0.0\n  frame_repeat_rate: 0.0\n");
}

void expect_increasing_stamps(const SimCapture& c) {
  for (std::size_t i = 1; i < c.frames.size(); ++i) {
    ASSERT_GT(c.frames[i].seq(), c.frames[i - 1].seq()) << "frames out of order";
    // Simulated time: exactly one camera period (40 ms) per seq, whatever the wall clock did.
    EXPECT_EQ(c.frames[i].stamp_ns() - c.frames[i - 1].stamp_ns(),
              40'000'000ull * (c.frames[i].seq() - c.frames[i - 1].seq()));
  }
  for (std::size_t i = 1; i < c.imu.size(); ++i) {
    ASSERT_GT(c.imu[i].seq(), c.imu[i - 1].seq()) << "IMU out of order";
    EXPECT_EQ(c.imu[i].stamp_ns() - c.imu[i - 1].stamp_ns(), 2'000'000ull * (c.imu[i].seq() - c.imu[i - 1].seq()));
  }
  for (std::size_t i = 1; i < c.truth.size(); ++i) {
    ASSERT_GT(c.truth[i].stamp_ns(), c.truth[i - 1].stamp_ns()) << "ground truth " << i;
    ASSERT_GT(c.truth[i].seq(), c.truth[i - 1].seq());
  }
  // Truth exists at every received frame's stamp (camera rate) as well as at the IMU rate.
  std::size_t j = 0, matched = 0;
  for (const auto& f : c.frames) {
    while (j < c.truth.size() && c.truth[j].stamp_ns() < f.stamp_ns()) ++j;
    if (j < c.truth.size() && c.truth[j].stamp_ns() == f.stamp_ns()) ++matched;
  }
  // Best-effort delivery of the 500 Hz truth loses some samples on a loaded machine (~10 % seen).
  EXPECT_GE(matched, c.frames.size() / 2);
}

TEST(HwBridgeSim, StreamsRatesAndSameSeedSameFrames) {
  const int dom_a = ts::unique_domain(40);
  const int dom_b = ts::unique_domain(40);
  SimCapture a(dom_a), b(dom_b);
  const std::uint64_t before_ns = runtime::realtime_ns();
  const std::string exact = exact_frame_timing_config();
  ts::Process pa({ts::bin("hw_bridge"), "sim", "--domain", std::to_string(dom_a), "--seed", "5", "--config", exact});
  ts::Process pb({ts::bin("hw_bridge"), "sim", "--domain", std::to_string(dom_b), "--seed", "5", "--config", exact});
  ASSERT_TRUE(spin_until({a.node.get(), b.node.get()}, 30, [&] { return !a.frames.empty() && !b.frames.empty(); }))
      << pa.err() << pb.err();
  const std::uint64_t t_first_ns = runtime::monotonic_ns();
  const std::size_t f0 = a.frames.size(), i0 = a.imu.size();
  spin_all({a.node.get(), b.node.get()}, 4.0);
  const double wall_s = static_cast<double>(runtime::monotonic_ns() - t_first_ns) * 1e-9;
  pa.signal(SIGTERM);
  pb.signal(SIGTERM);
  EXPECT_EQ(pa.wait(20), 0) << pa.err();
  EXPECT_EQ(pb.wait(20), 0) << pb.err();

  // Rates from the stamps are exact (checked per seq below); arrival is only checked loosely
  // (the machine is shared): at least half of what 25 Hz / 500 Hz would give.
  const double frame_rate = static_cast<double>(a.frames.size() - f0) / wall_s;
  const double imu_rate = static_cast<double>(a.imu.size() - i0) / wall_s;
  std::printf("sim: frames %.1f Hz, IMU %.1f Hz, ground truth %zu samples over %.1f s\n", frame_rate, imu_rate,
              a.truth.size(), wall_s);
  EXPECT_GT(frame_rate, 12.5);
  EXPECT_LT(frame_rate, 30.0);
  EXPECT_GT(imu_rate, 250.0);
  EXPECT_LT(imu_rate, 600.0);
  EXPECT_GT(a.truth.size(), a.imu.size() / 2);

  ASSERT_FALSE(a.frames.empty());
  EXPECT_EQ(a.frames.front().width_px(), 128);
  EXPECT_EQ(a.frames.front().height_px(), 96);
  EXPECT_EQ(a.frames.front().source(), "sim");
  EXPECT_TRUE(a.both_images);
  // The simulator clock starts at the wall-clock epoch: stamps are comparable across processes.
  EXPECT_GT(a.frames.front().stamp_ns(), before_ns);
  EXPECT_LT(a.frames.front().stamp_ns(), before_ns + 30'000'000'000ull);
  expect_increasing_stamps(a);
  expect_increasing_stamps(b);

  // Same seed, no set-points: byte-identical frames, compared by seq (the two runs started at
  // different wall times and their readers joined at different frames).
  int common = 0;
  for (const auto& [seq, h] : a.frame_hash) {
    auto it = b.frame_hash.find(seq);
    if (it == b.frame_hash.end()) continue;
    ++common;
    EXPECT_EQ(h, it->second) << "frame " << seq << " differs between two runs with seed 5";
  }
  EXPECT_GE(common, 40);
  // A different seed gives different noise (the comparison can fail).
  const int dom_c = ts::unique_domain(40);
  SimCapture c(dom_c);
  ts::Process pc({ts::bin("hw_bridge"), "sim", "--domain", std::to_string(dom_c), "--seed", "6", "--config", exact});
  ASSERT_TRUE(spin_until({c.node.get()}, 30, [&] { return c.frame_hash.size() >= 5; })) << pc.err();
  pc.signal(SIGTERM);
  EXPECT_EQ(pc.wait(20), 0);
  int differ = 0;
  for (const auto& [seq, h] : c.frame_hash) {
    auto it = a.frame_hash.find(seq);
    if (it != a.frame_hash.end() && it->second != h) ++differ;
  }
  EXPECT_GT(differ, 0);
}

TEST(HwBridgeSim, PitchSetpointAcceleratesBackwardAndNoSetpointHovers) {
  // No gusts, so the hover check is about the vehicle, not the weather. Both start hovering at
  // 1 m (the default start is on the floor).
  const std::string cfg = ts::write_temp_file("calm.yaml", "wind:\n  gust_std_m_s: 0.0\nvehicle:\n  initial_height_m: 1.0\n");
  const int dom_pitch = ts::unique_domain(40);
  const int dom_hover = ts::unique_domain(40);
  SimCapture pitch(dom_pitch), hover(dom_hover);
  auto& sp_pub = pitch.node->advertise<msg::AttitudeSetpoint>(pitch.node->topic(runtime::topic::kAttitudeSetpoint),
                                                               runtime::QosPreset::kCommand);
  ts::Process pp({ts::bin("hw_bridge"), "sim", "--domain", std::to_string(dom_pitch), "--config", cfg});
  ts::Process ph({ts::bin("hw_bridge"), "sim", "--domain", std::to_string(dom_hover), "--config", cfg});
  ASSERT_TRUE(spin_until({pitch.node.get(), hover.node.get()}, 30,
                         [&] { return !pitch.truth.empty() && !hover.truth.empty() && sp_pub.matched() > 0; }))
      << pp.err() << ph.err();
  msg::AttitudeSetpoint sp;
  std::uint32_t seq = 0;
  const double theta = 0.15;  // nose up: thrust tilts backward, toward -x_B (= -x_W at yaw 0)
  auto send = [&] {
    sp.stamp_ns(runtime::realtime_ns());
    sp.seq(seq++);
    sp.pitch_rad(theta);
    sp.height_ref_m(1.0);
    sp.armed(true);
    sp_pub.publish(sp);
  };
  spin_all({pitch.node.get(), hover.node.get()}, 3.0, send);
  pp.signal(SIGTERM);
  ph.signal(SIGTERM);
  EXPECT_EQ(pp.wait(20), 0) << pp.err();
  EXPECT_EQ(ph.wait(20), 0) << ph.err();

  const msg::GroundTruth& gp = pitch.truth.back();
  std::printf("pitch %.2f rad for ~3 s: v_W = (%.2f, %.2f, %.2f) m/s, pitch %.3f rad\n", theta, gp.v_W_m_s()[0],
              gp.v_W_m_s()[1], gp.v_W_m_s()[2], gp.rpy_rad()[1]);
  EXPECT_NEAR(gp.rpy_rad()[1], theta, 0.01);
  EXPECT_LT(gp.v_W_m_s()[0], -0.5);
  EXPECT_LT(gp.v_B_m_s()[0], -0.5);
  EXPECT_LT(std::fabs(gp.v_W_m_s()[1]), 0.1 * std::fabs(gp.v_W_m_s()[0]));
  EXPECT_NEAR(gp.height_m(), 1.0, 0.1);
  // Velocity grows monotonically (no sign flip along the way) once the tilt is established.
  EXPECT_LT(gp.v_W_m_s()[0], pitch.truth[pitch.truth.size() * 2 / 3].v_W_m_s()[0]);

  const msg::GroundTruth& gh = hover.truth.back();
  std::printf("hover: p_W = (%.4f, %.4f, %.4f) m, v_W = (%.4f, %.4f, %.4f) m/s\n", gh.p_W_m()[0], gh.p_W_m()[1],
              gh.p_W_m()[2], gh.v_W_m_s()[0], gh.v_W_m_s()[1], gh.v_W_m_s()[2]);
  EXPECT_LT(std::hypot(gh.v_W_m_s()[0], gh.v_W_m_s()[1]), 0.02);
  EXPECT_LT(std::hypot(gh.p_W_m()[0], gh.p_W_m()[1]), 0.02);
  EXPECT_NEAR(gh.height_m(), 1.0, 0.02);
  EXPECT_NEAR(gh.rpy_rad()[1], 0.0, 1e-3);
  std::remove(cfg.c_str());
}

TEST(HwBridgeSim, DisarmFallsToTheFloorAndTheDefaultStartStaysThere) {
  const std::string cfg = ts::write_temp_file("air.yaml", "wind:\n  gust_std_m_s: 0.0\nvehicle:\n  initial_height_m: 1.0\n");
  const int dom_fall = ts::unique_domain(40);
  const int dom_floor = ts::unique_domain(40);
  SimCapture fall(dom_fall), floor(dom_floor);
  auto& sp_pub = fall.node->advertise<msg::AttitudeSetpoint>(fall.node->topic(runtime::topic::kAttitudeSetpoint),
                                                              runtime::QosPreset::kCommand);
  ts::Process pf({ts::bin("hw_bridge"), "sim", "--domain", std::to_string(dom_fall), "--config", cfg});
  ts::Process pg({ts::bin("hw_bridge"), "sim", "--domain", std::to_string(dom_floor)});  // defaults
  ASSERT_TRUE(spin_until({fall.node.get(), floor.node.get()}, 30,
                         [&] { return !fall.truth.empty() && !floor.truth.empty() && sp_pub.matched() > 0; }))
      << pf.err() << pg.err();
  msg::AttitudeSetpoint sp;
  std::uint32_t seq = 0;
  auto send = [&] {
    sp.stamp_ns(runtime::realtime_ns());
    sp.seq(seq++);
    sp.height_ref_m(1.0);
    sp.armed(false);  // motors off: the height reference means nothing now
    sp_pub.publish(sp);
  };
  spin_all({fall.node.get(), floor.node.get()}, 2.0, send);
  pf.signal(SIGTERM);
  pg.signal(SIGTERM);
  EXPECT_EQ(pf.wait(20), 0) << pf.err();
  EXPECT_EQ(pg.wait(20), 0) << pg.err();

  ASSERT_FALSE(fall.truth.empty());
  const msg::GroundTruth& first = fall.truth.front();
  const msg::GroundTruth& last = fall.truth.back();
  std::printf("disarmed at %.2f m: on the floor %d at %.3f m, touchdown %.2f m/s\n", first.height_m(),
              static_cast<int>(last.on_ground()), last.height_m(), last.touchdown_speed_m_s());
  EXPECT_FALSE(first.on_ground());
  EXPECT_EQ(first.touchdown_speed_m_s(), 0.0);
  EXPECT_TRUE(last.on_ground());
  const double gear_m = sim::VehicleConfig{}.landing_gear_height_m;
  EXPECT_NEAR(last.height_m(), gear_m, 1e-9);
  EXPECT_EQ(last.v_W_m_s()[2], 0.0);
  // Free fall from the height it was at, a little less for drag.
  const double free_fall = std::sqrt(2.0 * 9.81 * (first.height_m() - gear_m));
  EXPECT_LT(last.touchdown_speed_m_s(), free_fall);
  EXPECT_GT(last.touchdown_speed_m_s(), 0.8 * free_fall);

  ASSERT_FALSE(floor.truth.empty());
  for (const auto& g : {floor.truth.front(), floor.truth.back()}) {
    EXPECT_TRUE(g.on_ground());
    EXPECT_NEAR(g.height_m(), gear_m, 1e-9);
    EXPECT_EQ(g.touchdown_speed_m_s(), 0.0);
  }
  std::remove(cfg.c_str());
}

TEST(HwBridgeSim, FallingBehindIsReportedAndStampsStayExact) {
  // SIGSTOP the simulator for a second: it must then say so (late ticks, max lag >= the stop in
  // its heartbeat) and catch up without stretching or skipping simulated time.
  const int dom = ts::unique_domain(40);
  SimCapture c(dom);
  std::string detail;
  c.node->subscribe<msg::Heartbeat>(std::string(runtime::topic::kHeartbeat), runtime::QosPreset::kState,
                                    [&](const msg::Heartbeat& h, const runtime::SampleMeta&) {
    if (h.node() == "hw_bridge_sim") detail = h.detail();
  });
  ts::Process p({ts::bin("hw_bridge"), "sim", "--domain", std::to_string(dom), "--config", exact_frame_timing_config()});
  ASSERT_TRUE(spin_until({c.node.get()}, 30, [&] { return c.frames.size() >= 5; })) << p.err();
  p.signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  p.signal(SIGCONT);
  const std::size_t before = c.frames.size();
  spin_all({c.node.get()}, 2.5);
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(20), 0) << p.err();
  std::printf("heartbeat after the stop: %s\n", detail.c_str());
  EXPECT_GT(c.frames.size(), before);
  expect_increasing_stamps(c);  // exactly 40 ms per frame seq across the stall
  const auto late = detail.find("late ticks ");
  ASSERT_NE(late, std::string::npos) << detail;
  EXPECT_GT(std::stoi(detail.substr(late + 11)), 0) << detail;
  const auto max = detail.find("(max ");
  ASSERT_NE(max, std::string::npos) << detail;
  // Measured after each tick's step, which may already have caught up 50 ms of the 1000.
  EXPECT_GE(std::stod(detail.substr(max + 5)), 800.0) << detail;
  EXPECT_NE(p.err().find("behind the wall clock"), std::string::npos) << p.err();
}

// ---------------------------------------------------------------------------------------------
// Dataset player.

struct CsvRow {
  double t = 0;
  std::optional<double> flow_x, flow_y, height;
};

std::optional<double> field(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return std::stod(s);
}

std::vector<CsvRow> read_flow_csv(const std::string& path) {
  std::vector<CsvRow> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    while (f.size() < 13) f.emplace_back();
    rows.push_back({std::stod(f[0]), field(f[1]), field(f[2]), field(f[5])});
  }
  return rows;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(HwBridgeRealData, ReplaysTakeAsRecordedAndEdgeFlowMatchesEfctlFlow) {
  EF_REQUIRE_DATASET("take3");
  const std::string dir = real_take();
  // What the take holds, read independently of the player: stamps per image, and which images
  // repeat their predecessor byte for byte (the player, like efctl flow, does not publish those).
  std::vector<double> stamps;
  {
    std::ifstream in(dir + "/%i.bmp.tme");
    ASSERT_TRUE(in) << dir;
    for (double t; in >> t;) stamps.push_back(t);
  }
  ASSERT_GT(stamps.size(), 300u);
  std::vector<std::size_t> expected;  // 0-based image indices the replay should contain
  std::string prev;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    std::string bytes = file_bytes(dir + "/" + std::to_string(i + 1) + ".bmp");
    ASSERT_FALSE(bytes.empty());
    if (bytes != prev) expected.push_back(i);
    if (i > 0) ASSERT_GT(stamps[i], stamps[i - 1]) << "take3 was expected to have increasing stamps";
    prev = std::move(bytes);
  }
  ds::OptiTrackTrack track;
  std::string err;
  ASSERT_TRUE(ds::read_optitrack(dir + "/position.dat", {}, track, err)) << err;

  const int dom = ts::unique_domain(40);
  auto obs = observer(dom);
  auto& n = *obs;
  std::vector<msg::StereoFrame> frames;
  std::vector<msg::ImuSample> imu;
  std::vector<msg::GroundTruth> truth;
  std::vector<msg::EdgeFlowResult> flow;
  int bad_content = 0;
  ds::GrayImage img;
  n.subscribe<msg::StereoFrame>(n.topic(runtime::topic::kStereoFrame), deep_sensor(n),
                                [&](const msg::StereoFrame& f, const runtime::SampleMeta&) {
    // Content check on the first frames: left = the RIGHT half of the file, right = the left half.
    if (frames.size() < 5 && f.seq() < expected.size()) {
      std::string e;
      const std::size_t idx = expected[f.seq()];
      if (ds::read_image(dir + "/" + std::to_string(idx + 1) + ".bmp", img, e) && img.width == 256) {
        for (int r = 0; r < img.height; ++r) {
          for (int c = 0; c < 128; ++c) {
            const std::size_t o = static_cast<std::size_t>(r * 128 + c);
            if (f.left()[o] != img.pixels[static_cast<std::size_t>(r * 256 + 128 + c)] ||
                f.right()[o] != img.pixels[static_cast<std::size_t>(r * 256 + c)]) {
              ++bad_content;
            }
          }
        }
      } else {
        ++bad_content;
      }
    }
    msg::StereoFrame h = f;
    h.left().clear();
    h.right().clear();
    frames.push_back(h);
  });
  n.subscribe<msg::ImuSample>(n.topic(runtime::topic::kImu), deep_sensor(n),
                              [&](const msg::ImuSample& s, const runtime::SampleMeta&) { imu.push_back(s); });
  n.subscribe<msg::GroundTruth>(n.topic(runtime::topic::kGroundTruth), deep_sensor(n),
                                [&](const msg::GroundTruth& g, const runtime::SampleMeta&) { truth.push_back(g); });
  n.subscribe<msg::EdgeFlowResult>(n.topic(runtime::topic::kFlow), deep_sensor(n),
                                   [&](const msg::EdgeFlowResult& r, const runtime::SampleMeta&) { flow.push_back(r); });

  // efctl flow runs the core with no rotation offset and a Config sized to the take (128x96);
  // the service gets the same: gyro off, the same maximum size (the histogram scaling depends on it).
  const std::string cfg =
      ts::write_temp_file("flow.yaml", "node:\n  use_gyro: false\nedgeflow:\n  max_width: 128\n  max_height: 96\n");
  ts::Process service({ts::bin("edgeflow_service"), "--domain", std::to_string(dom), "--config", cfg});
  ts::Process player({ts::bin("hw_bridge"), "dataset", dir, "--rate", "2", "--domain", std::to_string(dom),
                      "--wait-subscribers", "2"});
  const bool done = spin_until({obs.get()}, 120, [&] { return !player.running(); });
  ASSERT_TRUE(done) << "player did not finish: " << player.err();
  EXPECT_EQ(player.wait(5), 0) << player.err();
  spin_all({obs.get()}, 1.0);
  service.signal(SIGTERM);
  EXPECT_EQ(service.wait(20), 0) << service.err();
  std::remove(cfg.c_str());

  // Frames: every expected image, in order, with the recorded intervals as stamps.
  std::printf("dataset: %zu of %zu expected frames, %zu truth, %zu IMU, %zu flow results\n", frames.size(),
              expected.size(), truth.size(), imu.size(), flow.size());
  // The player's count is exact (its summary); arrival here is best-effort: >= 99 %, in order.
  EXPECT_GE(frames.size(), expected.size() * 99 / 100) << player.err();
  EXPECT_LE(frames.size(), expected.size());
  EXPECT_EQ(bad_content, 0);
  ASSERT_FALSE(frames.empty());
  ASSERT_EQ(frames[0].seq(), 0u) << "the first frame must arrive (the player waits for its readers)";
  const double t_first = stamps[expected[0]];
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::uint32_t seq = frames[k].seq();
    ASSERT_LT(seq, expected.size());
    if (k > 0) EXPECT_GT(seq, frames[k - 1].seq()) << "frames out of order";
    EXPECT_EQ(frames[k].source(), "dataset");
    EXPECT_EQ(frames[k].width_px(), 128);
    const double rec = stamps[expected[seq]] - t_first;
    const double got = static_cast<double>(frames[k].stamp_ns() - frames[0].stamp_ns()) * 1e-9;
    EXPECT_NEAR(got, rec, 2e-9) << "frame " << seq;
  }

  // Ground truth: one per cleaned OptiTrack sample, in order; velocity derived where possible.
  // The player's own count is exact; best-effort delivery of the small 100-400 Hz streams on a
  // loaded machine loses a few percent, so arrival is checked at 90 %.
  const std::string published = std::to_string(expected.size()) + " frames, " +
                                std::to_string(track.samples().size()) + " ground truth, ";
  EXPECT_NE(player.err().find(published), std::string::npos) << player.err();
  EXPECT_GE(truth.size(), track.samples().size() * 9 / 10);
  EXPECT_LE(truth.size(), track.samples().size());
  int with_velocity = 0;
  for (std::size_t i = 1; i < truth.size(); ++i) EXPECT_GT(truth[i].stamp_ns(), truth[i - 1].stamp_ns());
  for (const auto& g : truth) {
    with_velocity += g.velocity_valid() ? 1 : 0;
    EXPECT_TRUE(std::isfinite(g.height_m()));
  }
  EXPECT_GT(with_velocity, static_cast<int>(truth.size()) * 9 / 10);
  ASSERT_FALSE(truth.empty());
  EXPECT_NEAR(truth[truth.size() / 2].height_m(), 1.3, 0.3);  // take3 flies at about 1.3 m
  // Truth and frames share the recorded clock: the first OptiTrack sample precedes the first
  // image by the recorded amount.
  if (truth[0].seq() == 0) {
    const double gt_lead =
        static_cast<double>(static_cast<std::int64_t>(frames[0].stamp_ns() - truth[0].stamp_ns())) * 1e-9;
    EXPECT_NEAR(gt_lead, t_first - track.samples().front().t_s, 2e-9);
  }

  // Derived IMU: marked, rates only.
  ASSERT_GT(imu.size(), 100u);
  for (std::size_t i = 1; i < imu.size(); ++i) EXPECT_GT(imu[i].stamp_ns(), imu[i - 1].stamp_ns());
  for (const auto& s : imu) {
    EXPECT_TRUE(s.derived());
    EXPECT_FALSE(s.accel_valid());
    for (double w : s.gyro_rad_s()) EXPECT_TRUE(std::isfinite(w));
  }

  // EdgeFlow on the replay == efctl flow on the folder.
  const std::string csv = "/tmp/hw_bridge_test_" + std::to_string(::getpid()) + "_flow.csv";
  std::string out, eout;
  ASSERT_EQ(ts::run({ts::bin("efctl"), "flow", dir, "--csv", csv}, 120, &out, &eout), 0) << eout;
  const std::vector<CsvRow> rows = read_flow_csv(csv);
  std::remove(csv.c_str());
  ASSERT_EQ(rows.size(), stamps.size());
  std::map<std::uint32_t, const msg::StereoFrame*> frame_by_seq;
  for (const auto& f : frames) frame_by_seq[f.seq()] = &f;
  std::map<std::uint32_t, const msg::EdgeFlowResult*> by_seq;
  for (const auto& r : flow) by_seq[r.source_seq()] = &r;
  // The first frame has nothing to compare with: one result per later frame.
  // Best-effort with keep-last 5 on a shared machine: a stall of the service loses a frame now
  // and then (seen: up to 4 of 339 at --rate 4); 98 % must arrive.
  EXPECT_GE(by_seq.size(), (expected.size() - 1) * 98 / 100);
  // A frame the service missed (best-effort) changes its history: the next results legitimately
  // differ from efctl's until that frame has left the core's horizon (at most 10 frames plus the
  // current one). Those are left out of the comparison (and counted); at most a few frames go missing.
  constexpr std::size_t kHistory = 11;
  int compared = 0, mismatched = 0, after_gap = 0;
  for (std::size_t k = 1; k < expected.size(); ++k) {
    auto it = by_seq.find(static_cast<std::uint32_t>(k));
    if (it == by_seq.end()) continue;
    bool gap = false;
    for (std::size_t j = k > kHistory ? k - kHistory : 1; j < k; ++j) gap = gap || by_seq.count(static_cast<std::uint32_t>(j)) == 0;
    if (gap) {
      ++after_gap;
      continue;
    }
    const msg::EdgeFlowResult& r = *it->second;
    const CsvRow& row = rows[expected[k]];
    EXPECT_NEAR(row.t, stamps[expected[k]], 1e-6);
    if (auto f = frame_by_seq.find(static_cast<std::uint32_t>(k)); f != frame_by_seq.end()) {
      EXPECT_EQ(r.source_stamp_ns(), f->second->stamp_ns());
    }
    bool ok = true;
    // The CSV prints flow with 5 decimals and height with 4.
    if (row.flow_x) ok = ok && std::fabs(r.flow_x_px() - *row.flow_x) <= 1e-5 + 1e-6 * std::fabs(*row.flow_x);
    if (row.flow_y) ok = ok && std::fabs(r.flow_y_px() - *row.flow_y) <= 1e-5 + 1e-6 * std::fabs(*row.flow_y);
    ok = ok && (row.height.has_value() == r.height_valid());
    if (row.height && r.height_valid()) ok = ok && std::fabs(r.height_m() - *row.height) <= 1e-4;
    if (!ok) {
      ++mismatched;
      if (mismatched <= 5) {
        ADD_FAILURE() << "frame " << k << " (image " << expected[k] + 1 << "): service flow " << r.flow_x_px() << ", "
                      << r.flow_y_px() << " height " << r.height_m() << (r.height_valid() ? "" : " (invalid)")
                      << " vs efctl " << (row.flow_x ? *row.flow_x : NAN) << ", " << (row.flow_y ? *row.flow_y : NAN)
                      << " height " << (row.height ? *row.height : NAN);
      }
    }
    ++compared;
  }
  std::printf("EdgeFlow service vs efctl flow: %d frames compared, %d mismatched, %d left out after a missed frame\n",
              compared, mismatched, after_gap);
  EXPECT_EQ(mismatched, 0);
  EXPECT_GE(compared, static_cast<int>(expected.size() - 1) * 8 / 10);
}

TEST(HwBridgeDataset, LoopKeepsStampsIncreasing) {
  // A three-image generic folder (mono), replayed fast with --loop.
  const std::string dir = "/tmp/hw_bridge_test_" + std::to_string(::getpid()) + "_loop";
  ASSERT_EQ(std::system(("mkdir -p " + dir).c_str()), 0);
  ds::GrayImage g;
  g.width = 32;
  g.height = 24;
  std::string err;
  for (int i = 0; i < 3; ++i) {
    g.pixels.assign(32 * 24, static_cast<std::uint8_t>(40 + 50 * i));
    ASSERT_TRUE(ds::write_pgm(dir + "/" + std::to_string(i) + ".pgm", g, err)) << err;
  }
  std::ofstream(dir + "/stamps.txt") << "10.0\n10.1\n10.2\n";
  const int dom = ts::unique_domain(40);
  auto obs = observer(dom);
  std::vector<msg::StereoFrame> frames;
  obs->subscribe<msg::StereoFrame>(obs->topic(runtime::topic::kStereoFrame), deep_sensor(*obs),
                                   [&](const msg::StereoFrame& f, const runtime::SampleMeta&) { frames.push_back(f); });
  ts::Process player({ts::bin("hw_bridge"), "dataset", dir, "--rate", "5", "--loop", "--domain", std::to_string(dom),
                      "--wait-subscribers", "1"});
  ASSERT_TRUE(spin_until({obs.get()}, 60, [&] { return frames.size() >= 10; })) << player.err();
  player.signal(SIGTERM);
  EXPECT_EQ(player.wait(20), 0) << player.err();
  ASSERT_EQ(std::system(("rm -rf " + dir).c_str()), 0);
  // Loop period = recorded duration 0.2 s + the median interval 0.1 s.
  const double expect_rel[] = {0.0, 0.1, 0.2};
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& f = frames[k];
    EXPECT_TRUE(f.right().empty());
    ASSERT_EQ(f.left().size(), 32u * 24u);
    EXPECT_EQ(f.left()[0], 40 + 50 * (f.seq() % 3));
    if (k > 0) {
      EXPECT_GT(f.seq(), frames[k - 1].seq());
      EXPECT_GT(f.stamp_ns(), frames[k - 1].stamp_ns());
    }
    const double rel = static_cast<double>(f.stamp_ns() - frames[0].stamp_ns()) * 1e-9;
    const std::uint32_t loop = f.seq() / 3, first_loop = frames[0].seq() / 3;
    const double want = (loop - first_loop) * 0.3 + expect_rel[f.seq() % 3] - expect_rel[frames[0].seq() % 3];
    EXPECT_NEAR(rel, want, 2e-9) << "seq " << f.seq();
  }
}

TEST(HwBridgeDataset, MissingFolderIsAOneLineError) {
  std::string out, err;
  EXPECT_EQ(ts::run({ts::bin("hw_bridge"), "dataset", "/nonexistent/take", "--domain", "49"}, 30, &out, &err), 2);
  EXPECT_NE(err.find("/nonexistent/take"), std::string::npos) << err;
}

// ---------------------------------------------------------------------------------------------
// V4L2 and the command line.

TEST(HwBridgeV4l2, MissingDeviceIsAOneLineErrorExit1) {
  std::string out, err;
  EXPECT_EQ(ts::run({ts::bin("hw_bridge"), "v4l2", "--device", "/dev/video-nonexistent", "--domain", "49"}, 30, &out,
                    &err),
            1);
  EXPECT_NE(err.find("/dev/video-nonexistent"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

TEST(HwBridgeCli, BadOptionsExit2AndBadConfigNamesTheKey) {
  std::string out, err;
  EXPECT_EQ(ts::run({ts::bin("hw_bridge"), "sim", "--no-such-option"}, 30, &out, &err), 2);
  EXPECT_NE(err.find("--no-such-option"), std::string::npos) << err;
  EXPECT_EQ(ts::run({ts::bin("hw_bridge")}, 30, &out, &err), 2);
  EXPECT_EQ(ts::run({ts::bin("hw_bridge"), "dataset", real_take(), "--rate", "0"}, 30, &out, &err), 2);

  const std::string cfg = ts::write_temp_file("typo.yaml", "camera:\n  rate_hzz: 30\n");
  EXPECT_EQ(ts::run({ts::bin("hw_bridge"), "sim", "--config", cfg, "--domain", "49"}, 30, &out, &err), 1);
  EXPECT_NE(err.find("camera.rate_hzz"), std::string::npos) << err;
  const std::string bad = ts::write_temp_file("range.yaml", "vehicle:\n  mass_kg: -1\n");
  EXPECT_EQ(ts::run({ts::bin("hw_bridge"), "sim", "--config", bad, "--domain", "49"}, 30, &out, &err), 1);
  EXPECT_NE(err.find("vehicle.mass_kg"), std::string::npos) << err;
  std::remove(cfg.c_str());
  std::remove(bad.c_str());
}

}  // namespace
