#include "edgeflight/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "edgeflight/dataset/stereoboard.hpp"

namespace edgeflight::sim {
namespace {

const SimConfig& validated(const SimConfig& config) {
  config.validate();
  return config;
}

const dataset::OptiTrackTrack& non_empty(const dataset::OptiTrackTrack& track) {
  if (track.samples().empty()) throw std::invalid_argument("TrajectorySimulator: the track has no valid pose");
  return track;
}

}  // namespace

bool load_take_trajectory(const std::string& dir, TakeTrajectory& out, std::string& error) {
  dataset::Sequence seq;
  if (!dataset::open_sequence(dir, {}, seq, error)) return false;
  if (seq.optitrack_path.empty()) {
    error = dir + ": no position.dat (OptiTrack poses to fly along)";
    return false;
  }
  if (!dataset::read_optitrack(seq.optitrack_path, {}, out.track, error)) return false;
  out.optitrack_path = seq.optitrack_path;
  out.frame_stamps_s.clear();
  for (const dataset::FrameEntry& f : seq.frames) out.frame_stamps_s.push_back(f.stamp_s);
  return true;
}

Eigen::Vector3d optitrack_to_W(const dataset::Vec3d& p) { return {p.x, p.z, -p.y}; }

// The take's frame period: the median of its positive stamp intervals (bursts and gaps do not
// move it); 1 / rate_hz for fewer than two stamps.
double median_frame_interval_s(const std::vector<double>& stamps_s, double rate_hz) {
  const double median_s = dataset::median_positive_interval_s(stamps_s);
  return median_s > 0.0 ? median_s : 1.0 / rate_hz;
}

Eigen::Vector3d optitrack_to_rpy(const dataset::Vec3d& rpy, int yaw_sign) { return {rpy.x, rpy.y, yaw_sign * rpy.z}; }

TrajectorySimulator::TrajectorySimulator(const SimConfig& config, dataset::OptiTrackTrack track,
                                         std::vector<double> frame_stamps_s, const TrajectoryOptions& options)
    : TrajectorySimulator(validated(config), std::make_shared<const Texture>(Texture::from_config(config.texture)),
                          std::move(track), std::move(frame_stamps_s), options) {}

TrajectorySimulator::TrajectorySimulator(const SimConfig& config, std::shared_ptr<const Texture> texture,
                                         dataset::OptiTrackTrack track, std::vector<double> frame_stamps_s,
                                         const TrajectoryOptions& options)
    : config_(validated(config)),
      texture_(std::move(texture)),
      track_(non_empty(track)),
      options_(options),
      imu_(config_.imu, config_.seed),
      renderer_(config_.camera, texture_, config_.seed),
      // Declared before stamps_rec_s_: frame_stamps_s is not moved from yet.
      timing_(config_.camera, config_.seed, median_frame_interval_s(frame_stamps_s, config_.camera.rate_hz)),
      stamps_rec_s_(std::move(frame_stamps_s)) {
  if (!(options_.derivative_half_window_s > 0.0)) {
    throw std::invalid_argument("TrajectorySimulator: derivative_half_window_s must be > 0");
  }
  if (options_.yaw_sign < -1 || options_.yaw_sign > 1) throw std::invalid_argument("TrajectorySimulator: yaw_sign must be -1, 0 or +1");
  if (!(std::abs(options_.stamp_latency_s) <= 1.0)) throw std::invalid_argument("TrajectorySimulator: |stamp_latency_s| must be <= 1 s");
  if (stamps_rec_s_.empty()) throw std::invalid_argument("TrajectorySimulator: no frame stamp");
  for (const double t : stamps_rec_s_) {
    if (!std::isfinite(t)) throw std::invalid_argument("TrajectorySimulator: a frame stamp is not finite");
  }
  t0_rec_s_ = stamps_rec_s_.front();
  dt_ns_ = static_cast<std::uint64_t>(std::llround(1e9 / config_.physics_rate_hz));
  imu_every_steps_ = static_cast<std::uint64_t>(std::llround(config_.physics_rate_hz / config_.imu.rate_hz));
  time_ns_ = config_.start_time_ns;
  const auto half_exposure_ns = static_cast<std::uint64_t>(std::llround(0.5 * config_.camera.exposure_s * 1e9));
  std::uint64_t last = 0;
  for (const double t : stamps_rec_s_) {
    const std::uint64_t s = to_sim_ns(t);
    stamps_ns_.push_back(s);
    last = std::max(last, s + half_exposure_ns);
    deliver_ns_.push_back(last);
  }
  // The step at or after the last delivery instant.
  end_ns_ = time_ns_ + ((last - time_ns_ + dt_ns_ - 1) / dt_ns_) * dt_ns_;
  sub_poses_.resize(static_cast<std::size_t>(config_.camera.motion_blur_samples));
  const auto pixels = static_cast<std::size_t>(config_.camera.width_px) * static_cast<std::size_t>(config_.camera.height_px);
  left_.assign(pixels, 0);
  right_.assign(pixels, 0);
}

std::uint64_t TrajectorySimulator::to_sim_ns(double t_rec_s) const {
  // Stamps before the first frame (a non-increasing one) are clamped to it.
  const double rel_ns = std::max(0.0, (t_rec_s - t0_rec_s_) * 1e9);
  return config_.start_time_ns + static_cast<std::uint64_t>(std::llround(rel_ns));
}

double TrajectorySimulator::to_record_s(std::uint64_t t_ns) const {
  return t0_rec_s_ + static_cast<double>(t_ns - config_.start_time_ns) * 1e-9;
}

bool TrajectorySimulator::smoothed_pose_at(double t_rec_s, BodyPose& pose) const {
  // Trapezoid rule on the interpolated log, fine against its 20-33 Hz samples.
  constexpr int kIntervals = 32;
  const double h = options_.derivative_half_window_s;
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero(), sum_rpy = Eigen::Vector3d::Zero();
  for (int j = 0; j <= kIntervals; ++j) {
    dataset::Vec3d p, rpy;
    const double t = t_rec_s - h + 2.0 * h * j / kIntervals;
    if (!track_.position_at(t, p) || !track_.attitude_at(t, rpy)) return false;
    const double w = (j == 0 || j == kIntervals) ? 0.5 : 1.0;
    sum_p += w * optitrack_to_W(p);
    sum_rpy += w * optitrack_to_rpy(rpy, options_.yaw_sign);
  }
  pose.p_WB_m = sum_p / kIntervals;
  pose.rpy_rad = sum_rpy / kIntervals;
  return true;
}

bool TrajectorySimulator::pose_at(double t_rec_s, BodyPose& pose) const {
  if (options_.smooth_pose && smoothed_pose_at(t_rec_s, pose)) return true;
  dataset::Vec3d p, rpy;
  if (track_.position_at(t_rec_s, p) && track_.attitude_at(t_rec_s, rpy)) {
    pose.p_WB_m = optitrack_to_W(p);
    pose.rpy_rad = optitrack_to_rpy(rpy, options_.yaw_sign);
    return true;
  }
  const auto& s = track_.samples();
  const auto it = std::lower_bound(s.begin(), s.end(), t_rec_s,
                                   [](const dataset::OptiTrackSample& a, double t) { return a.t_s < t; });
  const dataset::OptiTrackSample* best = &s.back();
  if (it != s.end()) {
    best = &*it;
    if (it != s.begin() && t_rec_s - std::prev(it)->t_s < it->t_s - t_rec_s) best = &*std::prev(it);
  }
  pose.p_WB_m = optitrack_to_W({best->x_m, best->y_m, best->z_m});
  pose.rpy_rad = optitrack_to_rpy({best->roll_rad, best->pitch_rad, best->yaw_rad}, options_.yaw_sign);
  return false;
}

bool TrajectorySimulator::state_at(double t, VehicleState& st) const {
  const double h = options_.derivative_half_window_s;
  dataset::Vec3d p, rpy, v, v0, v1, e;
  if (!track_.position_at(t, p) || !track_.attitude_at(t, rpy) || !track_.velocity_at(t, h, v) ||
      !track_.velocity_at(t - h, h, v0) || !track_.velocity_at(t + h, h, v1) || !track_.euler_rates_at(t, h, e)) {
    return false;
  }
  st = VehicleState{};
  st.p_W_m = optitrack_to_W(p);
  st.v_W_m_s = optitrack_to_W(v);
  st.a_W_m_s2 = (optitrack_to_W(v1) - optitrack_to_W(v0)) / (2.0 * h);
  st.rpy_rad = optitrack_to_rpy(rpy, options_.yaw_sign);
  st.rpy_rate_rad_s = optitrack_to_rpy(e, options_.yaw_sign);
  // The dataset's derived gyro (ZYX formula on the Euler rates), with the yaw convention above.
  st.w_B_rad_s = body_rates_from_euler_rates(st.rpy_rad, st.rpy_rate_rad_s);
  st.on_ground = false;  // contact is not in a motion-capture log
  return true;
}

StepResult TrajectorySimulator::step_until_ns(std::uint64_t t_ns, SimulatorSink& sink, std::uint64_t max_steps) {
  StepResult result;
  while (t_ns >= time_ns_ + dt_ns_) {
    if (result.steps >= max_steps) {
      result.reached_target = false;
      ++counters_.budget_exhausted;
      break;
    }
    ++step_index_;
    time_ns_ += dt_ns_;
    ++counters_.steps;
    ++result.steps;
    if (step_index_ % imu_every_steps_ == 0) {
      VehicleState st;
      if (state_at(to_record_s(time_ns_), st)) {
        const ImuSample sample = imu_.sample(st, config_.vehicle.gravity_m_s2, time_ns_, imu_seq_);
        sink.on_imu(sample);
        GroundTruth truth = ground_truth_from_state(st, config_.camera, time_ns_);
        truth.seq = truth_seq_++;
        truth.trigger = GroundTruth::Trigger::kImu;
        truth.sensor_seq = imu_seq_;
        sink.on_ground_truth(truth);
        ++imu_seq_;
        ++counters_.imu_samples;
        ++result.imu_samples;
        ++result.ground_truths;
      } else {
        ++counters_.imu_skipped;
      }
    }
    while (next_frame_ < stamps_ns_.size() && deliver_ns_[next_frame_] <= time_ns_) emit_frame(next_frame_++, sink, result);
  }
  return result;
}

void TrajectorySimulator::emit_frame(std::size_t k, SimulatorSink& sink, StepResult& result) {
  const int k_sub = config_.camera.motion_blur_samples;
  const double stamp_s = stamps_rec_s_[k];
  const std::uint64_t stamp_ns = stamps_ns_[k];
  const FrameFate fate = timing_.next();
  if (fate.repeated && k > 0) {
    ++counters_.frames_repeated;  // left_ / right_ still hold the previous frame
  } else {
    const double exposure_mid_s = stamp_s - options_.stamp_latency_s - static_cast<double>(fate.stamp_error_ns) * 1e-9;
    bool valid = true;
    for (int j = 0; j < k_sub; ++j) {
      const double offset_s = sub_exposure_offset_s(config_.camera, j);
      valid = pose_at(exposure_mid_s + offset_s, sub_poses_[static_cast<std::size_t>(j)]) && valid;
    }
    if (!valid) ++counters_.frames_held;
    // The renderer applies the camera's pixel effects (blur, noise, gain, flicker, vignetting,
    // distortion, the right camera's offset).
    StereoRenderer::BlurSpan blur;
    const bool blurred = fate.blur_time_s > 0.0 && pose_at(exposure_mid_s - 0.5 * fate.blur_time_s, blur.from) &&
                         pose_at(exposure_mid_s + 0.5 * fate.blur_time_s, blur.to);
    renderer_.render(sub_poses_, left_.data(), right_.data(), stamp_ns, blurred ? &blur : nullptr);
  }
  VehicleState st;
  if (state_at(stamp_s, st)) {
    GroundTruth truth = ground_truth_from_state(st, config_.camera, stamp_ns);
    truth.seq = truth_seq_++;
    truth.trigger = GroundTruth::Trigger::kCamera;
    truth.sensor_seq = frame_seq_;
    sink.on_ground_truth(truth);
    ++result.ground_truths;
  }
  StereoFrameView frame;
  frame.stamp_ns = stamp_ns;
  frame.seq = frame_seq_++;
  frame.width_px = config_.camera.width_px;
  frame.height_px = config_.camera.height_px;
  frame.exposure_s = config_.camera.exposure_s;
  frame.left = left_.data();
  frame.right = right_.data();
  sink.on_frame(frame);
  ++counters_.frames;
  ++result.frames;
}

}  // namespace edgeflight::sim
