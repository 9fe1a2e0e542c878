#include "edgeflight/edgeflow_node/edgeflow_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/topics.hpp"

namespace edgeflight::edgeflow_node {

edgeflow::Config service_core_config() {
  edgeflow::Config c;
  c.max_width = 640;
  c.max_height = 480;
  return c;
}

EdgeFlowNode::EdgeFlowNode(runtime::Node& node, const NodeConfig& config, const edgeflow::Config& core)
    : node_(node),
      config_(config),
      core_(core),
      gyro_(config.gyro),
      camera_(config.camera),
      stamps_(core.horizon_max + 1),
      pub_(node.advertise<msg::EdgeFlowResult>(node.topic(runtime::topic::kFlow), runtime::QosPreset::kSensor)) {
  config_.validate();
  const auto max_bytes = static_cast<std::size_t>(core.max_width) * static_cast<std::size_t>(core.max_height);
  pending_.resize(static_cast<std::size_t>(config_.max_waiting_frames));
  for (auto& p : pending_) {
    p.frame.left().reserve(max_bytes);
    p.frame.right().reserve(max_bytes);
    // A tick more than twice late is a stall: it counts as two ticks (see CoverageWait).
    p.wait = geometry::CoverageWait(static_cast<std::uint64_t>(config_.gyro.max_wait_s * 1e9), 2 * kWaitTickNs);
  }
  // The IMU reader is registered first, so the executor drains it before the frames when both are
  // ready: a frame is judged with every IMU sample that had arrived by then.
  auto imu_qos = runtime::reader_qos(runtime::QosPreset::kSensor, node.dds_subscriber());
  imu_qos.history().depth = config_.imu_queue_depth;
  imu_sub_ = &node.subscribe<msg::ImuSample>(node.topic(runtime::topic::kImu), imu_qos,
                                 [this](const msg::ImuSample& s, const runtime::SampleMeta& m) { on_imu(s, m); });
  // Frames are on the latency path: served by the DDS thread that received them when the
  // executor is idle (Executor::Source::set_runs_inline).
  node.subscribe<msg::StereoFrame>(node.topic(runtime::topic::kStereoFrame), runtime::QosPreset::kSensor,
                                   [this](const msg::StereoFrame& f, const runtime::SampleMeta& m) { on_frame(f, m); })
      .set_runs_inline(true);
  node.set_state_source([this](runtime::NodeState& state, std::string& detail) { heartbeat_state(state, detail); });
  wait_timer_ = node.executor().add_timer(kWaitTickNs, [this] {
    if (pending_count_ == 0) return;
    // After a stall the executor runs timers before it drains readers: take the IMU samples that
    // may already be waiting before declaring them late.
    imu_sub_->drain();
    release_pending(runtime::monotonic_ns(), false);
  });
  arm_wait(false);
}

void EdgeFlowNode::arm_wait(bool waiting) {
  if (waiting == wait_armed_) return;
  wait_armed_ = waiting;
  imu_sub_->set_wakes(waiting);
  imu_sub_->set_runs_inline(waiting);  // the sample that covers a waiting frame releases it at once
  node_.executor().set_timer_active(wait_timer_, waiting);
}

EdgeFlowNode::Malformed EdgeFlowNode::check(const msg::StereoFrame& f, std::string& why) const {
  const int w = f.width_px();
  const int h = f.height_px();
  const auto& cfg = core_.config();
  if (w < 3 || h < 3) {
    why = "dimensions " + std::to_string(w) + "x" + std::to_string(h) + " too small";
    return Malformed::kTooSmall;
  }
  if (w > cfg.max_width || h > cfg.max_height) {
    why = "dimensions " + std::to_string(w) + "x" + std::to_string(h) + " exceed the configured maximum " +
          std::to_string(cfg.max_width) + "x" + std::to_string(cfg.max_height);
    return Malformed::kTooLarge;
  }
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (f.left().size() != n) {
    why = "left image has " + std::to_string(f.left().size()) + " bytes, expected " + std::to_string(n);
    return Malformed::kLength;
  }
  if (!f.right().empty() && f.right().size() != n) {
    why = "right image has " + std::to_string(f.right().size()) + " bytes, expected " + std::to_string(n) +
          " (or 0 for mono)";
    return Malformed::kLength;
  }
  return Malformed::kNone;
}

void EdgeFlowNode::on_imu(const msg::ImuSample& s, const runtime::SampleMeta&) {
  const Eigen::Vector3d w(s.gyro_rad_s()[0], s.gyro_rad_s()[1], s.gyro_rad_s()[2]);
  const auto r = gyro_.push(s.stamp_ns(), w);
  if (r != geometry::GyroIntegrator::PushStatus::kAccepted) {
    ++stats_.imu_rejected;
    if (r == geometry::GyroIntegrator::PushStatus::kNonFinite) {
      node_.counters().malformed.fetch_add(1);
    } else {
      node_.counters().dropped.fetch_add(1);
    }
    imu_log_.warn(runtime::monotonic_ns(), "IMU sample seq {} rejected: {}", s.seq(), geometry::to_string(r));
  }
  if (pending_count_ > 0) release_pending(runtime::monotonic_ns(), false);
}

void EdgeFlowNode::on_frame(const msg::StereoFrame& f, const runtime::SampleMeta&) {
  ++stats_.frames;
  std::string why;
  if (const Malformed m = check(f, why); m != Malformed::kNone) {
    ++stats_.malformed;
    node_.counters().malformed.fetch_add(1);
    malformed_log_[static_cast<std::size_t>(m)].warn(runtime::monotonic_ns(), "frame seq {} dropped: {}", f.seq(), why);
    return;
  }
  if (have_accepted_ && f.stamp_ns() <= last_accepted_stamp_ns_) {
    ++stats_.bad_stamp;
    node_.counters().dropped.fetch_add(1);
    stamp_log_.warn(runtime::monotonic_ns(), "frame seq {} dropped: stamp {} ns not after the previous frame's {} ns",
                    f.seq(), f.stamp_ns(), last_accepted_stamp_ns_);
    return;
  }
  have_accepted_ = true;
  last_accepted_stamp_ns_ = f.stamp_ns();
  // A frame whose interval the gyro does not cover yet waits for the IMU samples up to its stamp
  // (NodeConfig::gyro), and later frames queue behind it, so the search offset and the published
  // rotation do not depend on which reader the executor happened to drain first: a replayed
  // recording gives the same results bit for bit.
  const std::uint64_t now = runtime::monotonic_ns();
  imu_sub_->drain();
  release_pending(now, true);
  const bool wait = have_frame_ && gyro_.size() > 0 && gyro_.newest_stamp_ns() < f.stamp_ns();
  if (pending_count_ == 0 && !wait) {
    process(f);
    return;
  }
  Pending& p = slot(pending_count_);
  p.frame = f;  // capacity reserved at construction: copies bytes, allocates nothing
  p.wait.start(now);
  ++pending_count_;
  release_pending(now, false);  // it may be covered, behind nothing
}

void EdgeFlowNode::release_pending(std::uint64_t now_ns, bool make_room) {
  for (int i = 0; i < pending_count_; ++i) slot(i).wait.expired(now_ns);
  while (pending_count_ > 0) {
    Pending& p = slot(0);
    const bool covered = gyro_.newest_stamp_ns() >= p.frame.stamp_ns();
    const bool full = make_room && pending_count_ == static_cast<int>(pending_.size());
    if (!covered && !p.wait.expired(now_ns) && !full) break;
    if (!covered) ++stats_.imu_late;
    p.wait.stop();
    pending_head_ = (pending_head_ + 1) % static_cast<int>(pending_.size());
    --pending_count_;
    process(p.frame);
  }
  arm_wait(pending_count_ > 0);
}

void EdgeFlowNode::process(const msg::StereoFrame& f) {
  if (have_frame_ && (f.width_px() != width_ || f.height_px() != height_)) {
    ++stats_.size_changes;
    spdlog::info("frame size changed from {}x{} to {}x{}: EdgeFlow state reset", width_, height_, f.width_px(),
                 f.height_px());
    core_.reset();
  }
  if (f.width_px() != camera_.config().width_px || f.height_px() != camera_.config().height_px) {
    geometry::CameraConfig cam = camera_.config();
    cam.width_px = f.width_px();
    cam.height_px = f.height_px();
    camera_ = geometry::CameraModel(cam);  // sizes were checked above, so this cannot throw
  }
  const int w = f.width_px();
  const int h = f.height_px();

  edgeflow::Shift rot;
  if (config_.use_gyro && have_frame_) {
    const auto turn = gyro_.integrate(last_frame_stamp_ns_, f.stamp_ns());
    if (turn.valid()) {
      const Eigen::Vector2d px = camera_.rotational_flow_px(turn.dtheta_B_rad);
      rot.x_px = static_cast<float>(px.x());
      rot.y_px = static_cast<float>(px.y());
    } else {
      ++stats_.no_gyro_offset;
    }
  }

  const edgeflow::ImageView left{f.left().data(), w, h, w};
  const edgeflow::ImageView right{f.right().empty() ? nullptr : f.right().data(), w, h, w};
  const std::uint64_t t0 = runtime::monotonic_ns();
  const edgeflow::FlowResult r = core_.update(left, right, rot, static_cast<double>(f.stamp_ns()) * 1e-9);
  const std::uint64_t t1 = runtime::monotonic_ns();

  have_frame_ = true;
  last_frame_stamp_ns_ = f.stamp_ns();
  width_ = w;
  height_ = h;
  node_.counters().received.fetch_add(1);
  // Follow the core's history: what it stored, and when it started again.
  switch (r.status) {
    case edgeflow::Status::kNullImage:
    case edgeflow::Status::kBadSize:
    case edgeflow::Status::kBadStamp:
      break;  // not stored (the checks above make these unreachable from DDS input)
    case edgeflow::Status::kFirstFrame:
    case edgeflow::Status::kSizeChanged:
      stamps_.clear();
      [[fallthrough]];
    case edgeflow::Status::kOk:
    case edgeflow::Status::kNoFlow:
      stamps_.push(f.stamp_ns());
      break;
  }
  if (r.status != edgeflow::Status::kOk && r.status != edgeflow::Status::kNoFlow) {
    return;  // first frame after (re)start: nothing to compare with yet
  }

  // Never publish NaN: invalid values go out as 0 with their validity flag false.
  auto finite_or_zero = [](float v) { return std::isfinite(v) ? v : 0.f; };
  out_.stamp_ns(runtime::realtime_ns());
  out_.seq(seq_++);
  out_.source_stamp_ns(f.stamp_ns());
  out_.source_seq(f.seq());
  out_.flow_x_px(r.flow_x_valid ? finite_or_zero(r.flow_x_px) : 0.f);
  out_.flow_y_px(r.flow_y_valid ? finite_or_zero(r.flow_y_px) : 0.f);
  out_.div_x(r.flow_x_valid ? finite_or_zero(r.div_x) : 0.f);
  out_.div_y(r.flow_y_valid ? finite_or_zero(r.div_y) : 0.f);
  const bool height_ok = r.height_valid && std::isfinite(r.height_m);
  out_.height_valid(height_ok);
  out_.height_m(height_ok ? r.height_m : 0.f);
  out_.height_std_m(height_ok ? finite_or_zero(r.height_std_m) : 0.f);
  out_.height_measured(r.height_measured);
  out_.raw_height_m(finite_or_zero(r.raw_height_m));
  out_.disparity_px(finite_or_zero(r.disparity_px));
  out_.quality_x(r.flow_x_valid ? finite_or_zero(r.quality_x) : 0.f);
  out_.quality_y(r.flow_y_valid ? finite_or_zero(r.quality_y) : 0.f);
  out_.horizon_x(static_cast<std::uint16_t>(r.horizon_x));
  out_.horizon_y(static_cast<std::uint16_t>(r.horizon_y));
  out_.dt_s(static_cast<float>(r.dt_s));
  out_.search_offset_x_px(finite_or_zero(r.search_offset_x_px));
  out_.search_offset_y_px(finite_or_zero(r.search_offset_y_px));
  out_.compute_us(static_cast<float>(static_cast<double>(t1 - t0) * 1e-3));
  fill_rotation(r);
  if (pub_.publish(out_)) ++stats_.published;
}

void EdgeFlowNode::fill_rotation(const edgeflow::FlowResult& r) {
  const geometry::HorizonRotation rot = geometry::rotation_over_horizons(gyro_, stamps_, r.horizon_x, r.horizon_y);
  // The core's per-frame interval over the longer horizon must come from the same stamps: if the
  // two histories ever disagreed, the rotation would be integrated against the wrong frames.
  const double long_s = r.horizon_x >= r.horizon_y ? rot.horizon_x_s : rot.horizon_y_s;
  const int n_long = std::max(std::max(r.horizon_x, r.horizon_y), 1);
  const bool same_history = std::abs(long_s / n_long - r.dt_s) <= 1e-5;
  if (!same_history) {
    rotation_log_.warn(runtime::monotonic_ns(), "frame at {} ns: horizons {}/{} do not match the {} frame stamps kept",
                       stamps_.back(0), r.horizon_x, r.horizon_y, stamps_.size());
  }
  const bool valid = same_history && rot.valid;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    out_.dtheta_x_B_rad()[i] = valid ? rot.dtheta_x_B_rad[k] : 0.0;
    out_.dtheta_y_B_rad()[i] = valid ? rot.dtheta_y_B_rad[k] : 0.0;
    out_.w_B_rad_s()[i] = valid ? rot.w_B_rad_s[k] : 0.0;
  }
  out_.rotation_valid(valid);
  out_.horizon_x_s(same_history ? rot.horizon_x_s : 0.0);
  out_.horizon_y_s(same_history ? rot.horizon_y_s : 0.0);
  if (!valid) ++stats_.no_rotation;
}

void EdgeFlowNode::heartbeat_state(runtime::NodeState& state, std::string& detail) {
  // Degraded while rejects keep coming; back to active a few seconds after the last one.
  const std::uint64_t bad = stats_.malformed + stats_.bad_stamp + stats_.imu_rejected;
  const std::uint64_t now = runtime::monotonic_ns();
  if (bad != last_bad_count_) {
    last_bad_count_ = bad;
    last_bad_ns_ = now;
  }
  const bool degraded = bad > 0 && now - last_bad_ns_ < 5'000'000'000ull;
  state = degraded ? runtime::NodeState::kDegraded : runtime::NodeState::kActive;
  detail = summary();
}

std::string EdgeFlowNode::summary() const {
  return "frames " + std::to_string(stats_.frames) + ", published " + std::to_string(stats_.published) +
         ", malformed " + std::to_string(stats_.malformed) + ", bad stamps " + std::to_string(stats_.bad_stamp) +
         ", IMU rejected " + std::to_string(stats_.imu_rejected) + ", size changes " +
         std::to_string(stats_.size_changes) + ", IMU late " + std::to_string(stats_.imu_late) +
         ", without gyro offset " + std::to_string(stats_.no_gyro_offset) + ", without rotation " +
         std::to_string(stats_.no_rotation);
}

}  // namespace edgeflight::edgeflow_node
