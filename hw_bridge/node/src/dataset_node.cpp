#include "edgeflight/hw_bridge/dataset_node.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "edgeflight/hw_bridge/qos.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/topics.hpp"

namespace edgeflight::hw_bridge {
namespace {

// OptiTrack (X, Y up, Z) -> right-handed, z-down W = (X, Z, -Y).
std::array<double, 3> to_W(const dataset::Vec3d& v) { return {v.x, v.z, -v.y}; }

bool flagged(const dataset::FrameEntry& f) {
  return f.repeated_image || f.stamp_not_increasing || f.interval_too_short || !std::isfinite(f.stamp_s);
}

}  // namespace

DatasetPlayer::DatasetPlayer(runtime::Node& node, const DatasetArgs& args)
    : node_(node),
      args_(args),
      frame_pub_(node.advertise<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), runtime::QosPreset::kSensor)),
      imu_pub_(node.advertise<msg::ImuSample>(node.topic(runtime::topic::kImu), deep_sensor_writer(node))),
      truth_pub_(node.advertise<msg::GroundTruth>(node.topic(runtime::topic::kGroundTruth), deep_sensor_writer(node))) {
  dataset::Sequence seq;
  std::string err;
  if (!dataset::open_sequence(args.dir, {}, seq, err)) throw std::runtime_error(err);

  int skipped_flagged = 0, unreadable = 0;
  dataset::StereoFrame sf;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    const dataset::FrameEntry& fe = seq.frames[i];
    if (!args.keep_flagged && flagged(fe)) {
      ++skipped_flagged;
      continue;
    }
    if (fe.unreadable || !dataset::load_frame(seq, i, sf, err, frames_.empty() ? 0 : frames_.front().width,
                                              frames_.empty() ? 0 : frames_.front().height)) {
      ++unreadable;
      spdlog::warn("dataset: {} skipped: {}", fe.name, fe.unreadable ? "unreadable" : err);
      continue;
    }
    if (sf.left.width > 640 || sf.left.height > 480) {
      throw std::runtime_error(fe.path + ": " + std::to_string(sf.left.width) + "x" + std::to_string(sf.left.height) +
                               " exceeds the StereoFrame maximum of 640x480 per camera");
    }
    frames_.push_back({fe.stamp_s, sf.left.width, sf.left.height, std::move(sf.left.pixels),
                       sf.right.width > 0 ? std::move(sf.right.pixels) : std::vector<std::uint8_t>{}});
  }
  if (frames_.empty()) throw std::runtime_error(args.dir + ": no image could be replayed");

  dataset::OptiTrackTrack track;
  if (!seq.optitrack_path.empty()) {
    if (!dataset::read_optitrack(seq.optitrack_path, args.optitrack, track, err)) throw std::runtime_error(err);
    const double hw = args.derivative_half_window_s;
    for (const dataset::OptiTrackSample& s : track.samples()) {
      msg::GroundTruth g;
      g.p_W_m(to_W({s.x_m, s.y_m, s.z_m}));
      g.height_m(s.y_m);
      g.rpy_rad({s.roll_rad, s.pitch_rad, s.yaw_rad});
      const Eigen::Quaterniond q = Eigen::AngleAxisd(s.yaw_rad, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(s.pitch_rad, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(s.roll_rad, Eigen::Vector3d::UnitX());
      g.q_WB({q.w(), q.x(), q.y(), q.z()});
      dataset::Vec3d v, w;
      if (track.velocity_at(s.t_s, hw, v)) {
        const auto v_W = to_W(v);
        const Eigen::Vector3d v_B = q.conjugate() * Eigen::Vector3d(v_W[0], v_W[1], v_W[2]);
        g.v_W_m_s(v_W);
        g.v_B_m_s({v_B.x(), v_B.y(), v_B.z()});
        g.velocity_valid(true);
      } else {
        g.velocity_valid(false);
      }
      if (track.body_rates_at(s.t_s, hw, w)) g.w_B_rad_s({w.x, w.y, w.z});
      // Contact is unknown in a motion-capture log (the marker's height on the floor is not
      // logged, and take1's lift-off is the only contact): "not on the ground, no touchdown".
      g.on_ground(false);
      g.touchdown_speed_m_s(0.0);
      truth_.push_back(g);
      truth_t_rec_s_.push_back(s.t_s);
    }
    for (const dataset::DerivedRate& r : dataset::derived_body_rates(track, {args.imu_rate_hz, hw})) {
      imu_.push_back({r.t_s, {r.w_B_rad_s.x, r.w_B_rad_s.y, r.w_B_rad_s.z}});
    }
  }

  for (std::size_t i = 0; i < frames_.size(); ++i) events_.push_back({frames_[i].t_rec_s, Kind::kFrame, static_cast<std::uint32_t>(i)});
  for (std::size_t i = 0; i < truth_.size(); ++i) events_.push_back({truth_t_rec_s_[i], Kind::kTruth, static_cast<std::uint32_t>(i)});
  for (std::size_t i = 0; i < imu_.size(); ++i) events_.push_back({imu_[i].t_rec_s, Kind::kImu, static_cast<std::uint32_t>(i)});
  // Stable: at equal times the order above (frame, truth, IMU) is kept.
  std::stable_sort(events_.begin(), events_.end(), [](const Event& a, const Event& b) { return a.t_rec_s < b.t_rec_s; });
  t0_s_ = events_.front().t_rec_s;
  const double interval = seq.median_interval_s > 0.0 ? seq.median_interval_s : 0.1;
  loop_period_s_ = events_.back().t_rec_s - t0_s_ + interval;

  int max_w = 0, max_h = 0;
  for (const Frame& f : frames_) {
    max_w = std::max(max_w, f.width);
    max_h = std::max(max_h, f.height);
  }
  preview_ = std::make_unique<PreviewPublisher>(node, args.preview, max_w, max_h);
  frame_msg_.source("dataset");
  frame_msg_.exposure_s(0.f);
  imu_msg_.accel_valid(false);
  imu_msg_.derived(true);
  imu_msg_.accel_m_s2({0.0, 0.0, 0.0});

  spdlog::info("dataset: {} ({}): {} of {} images to replay ({} flagged{}, {} unreadable), {} OptiTrack samples, {} derived "
               "IMU samples at {} Hz; {:.1f} s recorded, rate x{}{}",
               seq.dir, dataset::to_string(seq.layout), frames_.size(), seq.frames.size(), skipped_flagged,
               args.keep_flagged ? " but kept" : " and skipped", unreadable, truth_.size(), imu_.size(), args.imu_rate_hz,
               events_.back().t_rec_s - t0_s_, args.rate, args.loop ? ", looping" : "");
  node.executor().add_timer(1'000'000ull, [this] { tick(); });
  node.executor().add_timer(1'000'000'000ull, [this] { update_detail(); });
  node.set_state(runtime::NodeState::kStarting, "waiting to start");
}

void DatasetPlayer::start() {
  start_wall_ns_ = runtime::realtime_ns();
  start_mono_ns_ = runtime::monotonic_ns();
  started_ = true;
  node_.set_state(runtime::NodeState::kActive, "replaying");
}

std::uint64_t DatasetPlayer::offset_ns(double t_rec_s) const {
  const double off = t_rec_s - t0_s_ + static_cast<double>(stats_.loops) * loop_period_s_;
  return static_cast<std::uint64_t>(std::llround(off * 1e9));
}

void DatasetPlayer::tick() {
  if (!started_) return;
  const std::uint64_t now = runtime::monotonic_ns();
  if (finished_) {
    // Let the last best-effort samples leave before the participant goes away.
    if (now - finished_mono_ns_ > 500'000'000ull) node_.request_stop();
    return;
  }
  const double elapsed_scaled_ns = static_cast<double>(now - start_mono_ns_) * args_.rate;
  while (next_ < events_.size()) {
    const Event& e = events_[next_];
    const std::uint64_t off = offset_ns(e.t_rec_s);
    if (static_cast<double>(off) > elapsed_scaled_ns) break;
    const double late_ns = (elapsed_scaled_ns - static_cast<double>(off)) / args_.rate;
    if (late_ns > 20e6) {
      ++stats_.late_events;
      late_log_.warn(now, "dataset: publishing {:.1f} ms behind the replay clock", late_ns * 1e-6);
    }
    publish(e, start_wall_ns_ + off);
    ++next_;
  }
  if (next_ == events_.size()) {
    if (args_.loop) {
      ++stats_.loops;
      next_ = 0;
      spdlog::info("dataset: loop {} starts", stats_.loops);
    } else {
      finished_ = true;
      finished_mono_ns_ = now;
      update_detail();
      spdlog::info("dataset: replay finished: {} frames, {} ground truth, {} IMU samples published ({} failed, {} late)",
                   stats_.frames_published, stats_.truth_published, stats_.imu_published, stats_.publish_failed,
                   stats_.late_events);
    }
  }
}

void DatasetPlayer::publish(const Event& e, std::uint64_t stamp_ns) {
  bool ok = false;
  switch (e.kind) {
    case Kind::kFrame: {
      const Frame& f = frames_[e.index];
      frame_msg_.stamp_ns(stamp_ns);
      frame_msg_.seq(frame_seq_++);
      frame_msg_.width_px(static_cast<std::uint16_t>(f.width));
      frame_msg_.height_px(static_cast<std::uint16_t>(f.height));
      frame_msg_.left().assign(f.left.begin(), f.left.end());
      frame_msg_.right().assign(f.right.begin(), f.right.end());
      ok = frame_pub_.publish(frame_msg_);
      if (ok) ++stats_.frames_published;
      preview_->offer(frame_msg_);
      break;
    }
    case Kind::kTruth: {
      msg::GroundTruth& g = truth_[e.index];
      g.stamp_ns(stamp_ns);
      g.seq(truth_seq_++);
      ok = truth_pub_.publish(g);
      if (ok) ++stats_.truth_published;
      break;
    }
    case Kind::kImu: {
      const Imu& s = imu_[e.index];
      imu_msg_.stamp_ns(stamp_ns);
      imu_msg_.seq(imu_seq_++);
      imu_msg_.gyro_rad_s({s.w_B_rad_s[0], s.w_B_rad_s[1], s.w_B_rad_s[2]});
      ok = imu_pub_.publish(imu_msg_);
      if (ok) ++stats_.imu_published;
      break;
    }
  }
  if (!ok) ++stats_.publish_failed;
}

void DatasetPlayer::update_detail() {
  std::string d = fmt::format("{} frames, {} truth, {} imu published; loop {}, late {}, failed {}{}",
                              stats_.frames_published, stats_.truth_published, stats_.imu_published, stats_.loops,
                              stats_.late_events, stats_.publish_failed, finished_ ? ", finished" : "");
  node_.set_state(started_ ? runtime::NodeState::kActive : runtime::NodeState::kStarting, d);
}

int run_dataset(const runtime::CommonOptions& common, const DatasetArgs& args) {
  runtime::Node node(runtime::node_options(common, "hw_bridge_dataset"));
  DatasetPlayer player(node, args);
  if (args.wait_subscribers > 0) {
    const std::uint64_t t0 = runtime::monotonic_ns();
    auto& ex = node.executor();
    // Frames are the stream that matters; the IMU and truth writers match in the same breath.
    while (true) {
      if (ex.spin_for(10'000'000ull) != 0 || ex.stopping()) return 0;
      if (player.frame_readers() >= args.wait_subscribers) break;
      if (static_cast<double>(runtime::monotonic_ns() - t0) * 1e-9 > args.wait_timeout_s) {
        throw std::runtime_error("dataset: " + std::to_string(player.frame_readers()) + " of " +
                                 std::to_string(args.wait_subscribers) + " frame readers matched within " +
                                 std::to_string(args.wait_timeout_s) + " s");
      }
    }
    // The writer sees a match before the reader has finished matching the writer; samples
    // written in between would be lost to it.
    if (ex.spin_for(1'000'000'000ull) != 0 || ex.stopping()) return 0;
  }
  player.start();
  return node.spin();
}

}  // namespace edgeflight::hw_bridge
