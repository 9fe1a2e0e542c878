#include "edgeflight/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace edgeflight::sim {
namespace {

const SimConfig& validated(const SimConfig& config) {
  config.validate();
  return config;
}

std::shared_ptr<const Texture> checked(std::shared_ptr<const Texture> texture) {
  if (!texture) {
    throw std::invalid_argument("Simulator: texture is null");
  }
  return texture;
}

double unwrap_towards(double angle, double reference) {
  while (angle - reference > kPi) angle -= 2.0 * kPi;
  while (angle - reference < -kPi) angle += 2.0 * kPi;
  return angle;
}

}  // namespace

Simulator::Simulator(const SimConfig& config)
    : Simulator(validated(config), std::make_shared<const Texture>(Texture::from_config(config.texture))) {}

Simulator::Simulator(const SimConfig& config, std::shared_ptr<const Texture> texture)
    : config_(validated(config)),
      texture_(checked(std::move(texture))),
      vehicle_(config_.vehicle),
      wind_(config_.wind, config_.seed),
      imu_(config_.imu, config_.seed),
      renderer_(config_.camera, texture_, config_.seed),
      frame_timing_(config_.camera, config_.seed, 1.0 / config_.camera.rate_hz),
      vibration_(config_.vibration, config_.vehicle.mass_kg * config_.vehicle.gravity_m_s2),
      baro_(config_.baro, config_.seed),
      height_estimator_(config_.baro.filter_time_constant_s, -vehicle_.state().p_W_m.z()) {
  dt_ns_ = static_cast<std::uint64_t>(std::llround(1e9 / config_.physics_rate_hz));
  imu_every_steps_ = static_cast<std::uint64_t>(std::llround(config_.physics_rate_hz / config_.imu.rate_hz));
  frame_every_steps_ = static_cast<std::uint64_t>(std::llround(config_.physics_rate_hz / config_.camera.rate_hz));
  const double half_exposure_steps = 0.5 * config_.camera.exposure_s * config_.physics_rate_hz;
  half_exposure_steps_ = static_cast<std::uint64_t>(std::ceil(half_exposure_steps - 1e-9));
  time_ns_ = config_.start_time_ns;
  hover_height_m_ = config_.vehicle.initial_height_m;
  hover_armed_ = !vehicle_.state().on_ground;  // started hovering: it keeps doing so until told otherwise
  if (config_.baro.rate_hz > 0.0) {
    baro_every_steps_ = static_cast<std::uint64_t>(std::llround(config_.physics_rate_hz / config_.baro.rate_hz));
  }
  attitude_delay_.assign(static_cast<std::size_t>(std::llround(config_.vehicle.attitude_delay_s * config_.physics_rate_hz)),
                         AttitudeRefs{});
  rotor_ = vibration_.phase_after(RotorPhase{}, vehicle_.state().thrust_n, 0.0);

  ring_.resize(static_cast<std::size_t>(2 * half_exposure_steps_ + 3));
  for (Snapshot& s : ring_) {
    s.stamp_ns = time_ns_;
    s.state = vehicle_.state();
    s.rotor = rotor_;
  }
  schedule_frame(frame_every_steps_);
  sub_poses_.resize(static_cast<std::size_t>(config_.camera.motion_blur_samples));
  const std::size_t pixels = static_cast<std::size_t>(config_.camera.width_px) * static_cast<std::size_t>(config_.camera.height_px);
  left_.assign(pixels, 0);
  right_.assign(pixels, 0);
}

double Simulator::time_s() const { return static_cast<double>(time_ns_ - config_.start_time_ns) * 1e-9; }

bool Simulator::set_attitude_setpoint(const AttitudeSetpoint& setpoint) {
  const bool finite = std::isfinite(setpoint.roll_rad) && std::isfinite(setpoint.pitch_rad) &&
                      std::isfinite(setpoint.yaw_rate_rad_s) && std::isfinite(setpoint.height_ref_m);
  if (!finite || setpoint.height_ref_m < 0.0 || (have_setpoint_ && setpoint.stamp_ns < setpoint_.stamp_ns)) {
    ++counters_.setpoints_rejected;
    return false;
  }
  setpoint_ = setpoint;
  have_setpoint_ = true;
  hover_height_m_ = setpoint.height_ref_m;
  hover_armed_ = setpoint.armed;
  ++counters_.setpoints_accepted;
  return true;
}

StepResult Simulator::step_until_ns(std::uint64_t t_ns, SimulatorSink& sink, std::uint64_t max_steps) {
  StepResult result;
  while (t_ns >= time_ns_ + dt_ns_) {
    if (result.steps >= max_steps) {
      result.reached_target = false;
      ++counters_.budget_exhausted;
      break;
    }
    step_once(sink, result);
  }
  return result;
}

StepResult Simulator::step_until(double t_s, SimulatorSink& sink, std::uint64_t max_steps) {
  if (!(t_s > 0.0)) {
    return {};
  }
  // Offset in integers: a wall-clock epoch in start_time_ns has no ns resolution as a double.
  const auto offset_ns = static_cast<std::uint64_t>(std::llround(std::min(t_s, 1e9) * 1e9));
  return step_until_ns(config_.start_time_ns + offset_ns, sink, max_steps);
}

void Simulator::step_once(SimulatorSink& sink, StepResult& result) {
  const auto timeout_ns = static_cast<std::int64_t>(std::llround(config_.vehicle.setpoint_timeout_s * 1e9));
  const auto age_ns = static_cast<std::int64_t>(time_ns_ - setpoint_.stamp_ns);
  AttitudeSetpoint active;
  // Fresh within the timeout either way: a stamp far in the future is a clock mix-up (e.g. wall
  // time against a simulator clock starting at 0), not a reason to follow it forever.
  if (have_setpoint_ && age_ns <= timeout_ns && age_ns >= -timeout_ns) {
    active = setpoint_;
  } else {
    active.height_ref_m = hover_height_m_;  // level, no yaw rate: hover where we are told to
    active.armed = hover_armed_;
    ++counters_.steps_hovering;
  }
  if (!active.armed) ++counters_.steps_disarmed;
  delay_attitude_refs(active);
  const double dt_s = static_cast<double>(dt_ns_) * 1e-9;
  const Eigen::Vector3d& wind_W = wind_.step(dt_s);
  const HeightFeedback estimate{height_estimator_.height_m(), height_estimator_.climb_m_s()};
  vehicle_.step(active, wind_W, dt_s, baro_every_steps_ > 0 ? &estimate : nullptr);
  rotor_ = vibration_.phase_after(rotor_, vehicle_.state().thrust_n, dt_s);
  counters_.touchdowns = vehicle_.touchdowns();
  ++step_index_;
  time_ns_ += dt_ns_;
  ++counters_.steps;
  ++result.steps;
  Snapshot& snap = ring_[static_cast<std::size_t>(step_index_ % ring_.size())];
  snap.stamp_ns = time_ns_;
  snap.state = vehicle_.state();
  snap.rotor = rotor_;

  if (step_index_ % imu_every_steps_ == 0) {
    const ImuSample sample =
        imu_.sample(vehicle_.state(), config_.vehicle.gravity_m_s2, time_ns_, imu_seq_, vibration_.at(rotor_));
    // The autopilot's vertical channel integrates this accelerometer sample, rotated with its
    // attitude (taken as the true one): a_W = R_WB f_B + g_W, up = -z.
    const Eigen::Vector3d f_B(sample.accel_m_s2[0], sample.accel_m_s2[1], sample.accel_m_s2[2]);
    const double up_accel = -(rotation_from_rpy(vehicle_.state().rpy_rad) * f_B).z() - config_.vehicle.gravity_m_s2;
    height_estimator_.predict(up_accel, 1.0 / config_.imu.rate_hz);
    sink.on_imu(sample);
    GroundTruth truth = truth_from(vehicle_.state(), time_ns_);
    truth.seq = truth_seq_++;
    truth.trigger = GroundTruth::Trigger::kImu;
    truth.sensor_seq = imu_seq_;
    sink.on_ground_truth(truth);
    ++imu_seq_;
    ++counters_.imu_samples;
    ++result.imu_samples;
    ++result.ground_truths;
  }
  if (baro_every_steps_ > 0 && step_index_ % baro_every_steps_ == 0) {
    height_estimator_.correct(baro_.sample(-vehicle_.state().p_W_m.z()), 1.0 / config_.baro.rate_hz);
  }
  if (frame_pending_ && pending_frame_.stamp_ns <= time_ns_) deliver_frame(sink, result);
  if (step_index_ >= next_render_step_) {
    const std::uint64_t stamp_ns = config_.start_time_ns + next_tick_step_ * dt_ns_;
    const auto exposure_ns = static_cast<std::uint64_t>(static_cast<std::int64_t>(stamp_ns) - next_fate_.stamp_error_ns);
    const FrameFate fate = next_fate_;
    schedule_frame(next_tick_step_ + frame_every_steps_);
    emit_frame(stamp_ns, exposure_ns, fate, sink, result);
  }
}

void Simulator::schedule_frame(std::uint64_t tick_step) {
  // The stamp error stays below 0.45 periods (FrameTiming), so exposures keep their order and
  // the first one lies after the start.
  next_fate_ = frame_timing_.next();
  next_tick_step_ = tick_step;
  const std::int64_t dt = static_cast<std::int64_t>(dt_ns_);
  const std::int64_t later_ns = -next_fate_.stamp_error_ns;  // exposure after the tick
  const std::int64_t shift_steps = later_ns >= 0 ? (later_ns + dt - 1) / dt : -((-later_ns) / dt);
  next_render_step_ = static_cast<std::uint64_t>(static_cast<std::int64_t>(tick_step + half_exposure_steps_) + shift_steps);
}

void Simulator::delay_attitude_refs(AttitudeSetpoint& active) {
  if (attitude_delay_.empty()) return;
  // The slot at the head was written one ring length (the delay in steps) ago.
  AttitudeRefs& slot = attitude_delay_[attitude_delay_head_];
  const AttitudeRefs delayed = slot;
  slot = {active.roll_rad, active.pitch_rad, active.yaw_rate_rad_s};
  attitude_delay_head_ = (attitude_delay_head_ + 1) % attitude_delay_.size();
  active.roll_rad = delayed.roll_rad;
  active.pitch_rad = delayed.pitch_rad;
  active.yaw_rate_rad_s = delayed.yaw_rate_rad_s;
}

VehicleState Simulator::state_at(std::uint64_t t_ns, RotorPhase* rotor) const {
  const std::uint64_t start = config_.start_time_ns;
  const std::uint64_t rel = t_ns > start ? t_ns - start : 0;
  std::uint64_t i0 = rel / dt_ns_;
  double f = static_cast<double>(rel % dt_ns_) / static_cast<double>(dt_ns_);
  const std::uint64_t oldest = step_index_ + 1 > ring_.size() ? step_index_ + 1 - ring_.size() : 0;
  if (i0 < oldest) {
    i0 = oldest;
    f = 0.0;
  }
  if (i0 >= step_index_) {
    const Snapshot& last = ring_[static_cast<std::size_t>(step_index_ % ring_.size())];
    if (rotor != nullptr) *rotor = last.rotor;
    return last.state;
  }
  const Snapshot& sa = ring_[static_cast<std::size_t>(i0 % ring_.size())];
  const Snapshot& sb = ring_[static_cast<std::size_t>((i0 + 1) % ring_.size())];
  if (rotor != nullptr) {
    // The phase advances at the next step's rotor speed over that step (as phase_after did).
    *rotor = sb.rotor;
    rotor->phase_rad = std::fmod(sa.rotor.phase_rad + 2.0 * kPi * sb.rotor.rotor_hz * f * static_cast<double>(dt_ns_) * 1e-9,
                                 2.0 * kPi);
  }
  const VehicleState& a = sa.state;
  const VehicleState& b = sb.state;
  VehicleState s = b;
  s.p_W_m = a.p_W_m + f * (b.p_W_m - a.p_W_m);
  s.v_W_m_s = a.v_W_m_s + f * (b.v_W_m_s - a.v_W_m_s);
  Eigen::Vector3d rpy_b = b.rpy_rad;
  rpy_b.z() = unwrap_towards(rpy_b.z(), a.rpy_rad.z());
  s.rpy_rad = a.rpy_rad + f * (rpy_b - a.rpy_rad);
  s.w_B_rad_s = a.w_B_rad_s + f * (b.w_B_rad_s - a.w_B_rad_s);
  return s;
}

GroundTruth ground_truth_from_state(const VehicleState& state, const CameraConfig& camera, std::uint64_t stamp_ns) {
  GroundTruth g;
  g.stamp_ns = stamp_ns;
  const Eigen::Matrix3d R_WB = rotation_from_rpy(state.rpy_rad);
  const Eigen::Vector3d v_B = R_WB.transpose() * state.v_W_m_s;
  Eigen::Quaterniond q_WB(R_WB);
  q_WB.normalize();
  if (q_WB.w() < 0.0) {
    q_WB.coeffs() *= -1.0;  // one sign convention: w >= 0
  }
  const Eigen::Vector3d p_BC(camera.p_BC_m[0], camera.p_BC_m[1], camera.p_BC_m[2]);
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    g.p_W_m[k] = state.p_W_m[i];
    g.v_W_m_s[k] = state.v_W_m_s[i];
    g.v_B_m_s[k] = v_B[i];
    g.rpy_rad[k] = state.rpy_rad[i];
    g.w_B_rad_s[k] = state.w_B_rad_s[i];
  }
  g.q_WB = {q_WB.w(), q_WB.x(), q_WB.y(), q_WB.z()};
  g.height_m = -(state.p_W_m + R_WB * p_BC).z();
  g.on_ground = state.on_ground;
  g.touchdown_speed_m_s = state.touchdown_speed_m_s;
  return g;
}

GroundTruth Simulator::truth_from(const VehicleState& state, std::uint64_t stamp_ns) const {
  return ground_truth_from_state(state, config_.camera, stamp_ns);
}

GroundTruth Simulator::ground_truth_now() const { return truth_from(vehicle_.state(), time_ns_); }

void Simulator::emit_frame(std::uint64_t stamp_ns, std::uint64_t exposure_ns, const FrameFate& fate, SimulatorSink& sink,
                           StepResult& result) {
  if (fate.dropped) {
    ++counters_.frames_dropped;
    return;
  }
  // A repeat needs a previous frame; the first one is rendered.
  const bool repeat = fate.repeated && frame_seq_ > 0;
  if (repeat) {
    ++counters_.frames_repeated;
  } else {
    render_frame(exposure_ns, fate.blur_time_s);
  }

  GroundTruth truth = truth_from(state_at(exposure_ns), exposure_ns);
  truth.seq = truth_seq_++;
  truth.trigger = GroundTruth::Trigger::kCamera;
  truth.sensor_seq = frame_seq_;
  sink.on_ground_truth(truth);
  ++result.ground_truths;

  // The truth keeps the exposure instant; the delivered stamp is the camera's regular tick, which
  // carries the stamp error (as on the board: regular stamps, irregular captures).
  StereoFrameView& frame = pending_frame_;
  frame.stamp_ns = stamp_ns;
  frame.seq = frame_seq_++;
  frame.width_px = config_.camera.width_px;
  frame.height_px = config_.camera.height_px;
  frame.exposure_s = config_.camera.exposure_s;
  frame.left = left_.data();
  frame.right = right_.data();
  frame_pending_ = true;
  if (frame.stamp_ns <= time_ns_) deliver_frame(sink, result);
}

void Simulator::deliver_frame(SimulatorSink& sink, StepResult& result) {
  frame_pending_ = false;
  sink.on_frame(pending_frame_);
  ++counters_.frames;
  ++result.frames;
}

void Simulator::render_frame(std::uint64_t exposure_ns, double blur_time_s) {
  const int k_sub = config_.camera.motion_blur_samples;
  for (int k = 0; k < k_sub; ++k) {
    const double offset_ns = sub_exposure_offset_s(config_.camera, k) * 1e9;
    const auto t = static_cast<std::uint64_t>(static_cast<double>(exposure_ns) + std::round(offset_ns));
    RotorPhase rotor;
    const VehicleState s = state_at(t, &rotor);
    BodyPose& pose = sub_poses_[static_cast<std::size_t>(k)];
    pose.p_WB_m = s.p_W_m;
    pose.rpy_rad = s.rpy_rad;
    if (vibration_.enabled()) {
      // The vibration's rotation is a fraction of a milliradian: added to the Euler angles
      // (equal to body-axis angles near level) without a measurable error.
      const VibrationSample v = vibration_.at(rotor);
      pose.p_WB_m += rotation_from_rpy(s.rpy_rad) * v.p_B_m;
      pose.rpy_rad += v.angle_B_rad;
    }
  }
  if (!(blur_time_s > 0.0)) {
    renderer_.render(sub_poses_, left_.data(), right_.data(), exposure_ns);
    return;
  }
  // The blur time reaches past the states simulated so far: the motion over it is the state's
  // velocity and Euler rates at the exposure instant (a frame period at most: smooth at 1 kHz).
  const VehicleState s = state_at(exposure_ns);
  StereoRenderer::BlurSpan blur;
  blur.from.p_WB_m = s.p_W_m - 0.5 * blur_time_s * s.v_W_m_s;
  blur.to.p_WB_m = s.p_W_m + 0.5 * blur_time_s * s.v_W_m_s;
  blur.from.rpy_rad = s.rpy_rad - 0.5 * blur_time_s * s.rpy_rate_rad_s;
  blur.to.rpy_rad = s.rpy_rad + 0.5 * blur_time_s * s.rpy_rate_rad_s;
  renderer_.render(sub_poses_, left_.data(), right_.data(), exposure_ns, &blur);
}

}  // namespace edgeflight::sim
