#include "edgeflight/controller/controller.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace edgeflight::controller {
namespace {
std::uint64_t ns_from_s(double s) { return s <= 0.0 ? 0 : static_cast<std::uint64_t>(std::llround(s * 1e9)); }
bool finite(float v) { return std::isfinite(v); }
}  // namespace

Controller::Controller(const ControllerConfig& config)
    : config_((config.validate(), config)),
      camera_(config_.camera),
      gyro_(config_.gyro),
      estimator_(config_.estimator, camera_),
      guidance_(config_.guidance),
      modes_(config_.modes) {
  height_ref_m_ = config_.guidance.hover_height_m;
  setpoint_.height_ref_m = height_ref_m_;
  // The controller looks at a waiting result only at its set-point rate when the IMU is silent,
  // too seldom to tell a stall from its own period: any gap counts, up to the whole wait.
  wait_ = geometry::CoverageWait(ns_from_s(config_.gyro.max_wait_s), ns_from_s(config_.gyro.max_wait_s));
}

const Counters& Controller::counters() const {
  counters_.failsafes = modes_.failsafe_entries();
  counters_.link_loss_hovers = modes_.link_loss_hovers();
  counters_.link_loss_landings = modes_.link_loss_landings();
  counters_.recoveries = modes_.recoveries();
  return counters_;
}

double Controller::age_s(std::uint64_t now_ns, std::uint64_t then_ns, bool ever) {
  if (!ever) return Health::kNever;
  if (now_ns <= then_ns) return 0.0;
  return static_cast<double>(now_ns - then_ns) * 1e-9;
}

InputStatus Controller::on_imu(const ImuInput& imu, std::uint64_t now_ns) {
  InputStatus s = InputStatus::kAccepted;
  if (imu.accel_valid && !imu.accel_B_m_s2.allFinite()) s = InputStatus::kNonFinite;
  else {
    switch (gyro_.push(imu.stamp_ns, imu.w_B_rad_s)) {
      case geometry::GyroIntegrator::PushStatus::kAccepted: s = InputStatus::kAccepted; break;
      case geometry::GyroIntegrator::PushStatus::kNonFinite: s = InputStatus::kNonFinite; break;
      case geometry::GyroIntegrator::PushStatus::kOutOfOrder: s = InputStatus::kOutOfOrder; break;
    }
  }
  if (counters_.imu.add(s)) {
    have_imu_ = true;
    imu_rx_ns_ = now_ns;
    process_pending(now_ns, false);
  }
  return s;
}

InputStatus Controller::on_flow(const FlowInput& f, std::uint64_t now_ns) {
  InputStatus s = InputStatus::kAccepted;
  if (!finite(f.flow_x_px) || !finite(f.flow_y_px) || !finite(f.div_x) || !finite(f.div_y) ||
      !finite(f.quality_x) || !finite(f.quality_y) || !std::isfinite(f.dt_s) ||
      (f.height_valid && !finite(f.height_m))) {
    s = InputStatus::kNonFinite;
  } else if (f.quality_x < 0.f || f.quality_x > 1.f || f.quality_y < 0.f || f.quality_y > 1.f || f.dt_s < 0.0 ||
             f.horizon_x < 0 || f.horizon_y < 0 || f.horizon_x > 1000 || f.horizon_y > 1000) {
    s = InputStatus::kOutOfRange;
  } else if (have_flow_ && f.source_stamp_ns <= last_flow_stamp_ns_) {
    s = InputStatus::kOutOfOrder;
  }
  if (!counters_.flow.add(s)) return s;
  have_flow_ = true;
  flow_rx_ns_ = now_ns;
  last_flow_stamp_ns_ = f.source_stamp_ns;
  process_pending(now_ns, true);  // a newer frame: the older one waits no longer
  if (gyro_.size() > 0 && gyro_.newest_stamp_ns() < f.source_stamp_ns && config_.gyro.max_wait_s > 0.0) {
    pending_ = true;
    pending_flow_ = f;
    wait_.start(now_ns);
  } else {
    process_flow(f, now_ns);
  }
  return s;
}

void Controller::process_pending(std::uint64_t now_ns, bool deadline) {
  if (!pending_) return;
  const bool covered = gyro_.newest_stamp_ns() >= pending_flow_.source_stamp_ns;
  const bool waited = wait_.expired(now_ns);
  if (!covered && !waited && !deadline) return;
  pending_ = false;
  process_flow(pending_flow_, now_ns);
}

void Controller::process_flow(const FlowInput& f, std::uint64_t now_ns) {
  RotationOverFrame rot;
  if (f.dt_s > 0.0) {
    const std::uint64_t t1 = f.source_stamp_ns;
    auto over = [&](int horizon) {
      const std::uint64_t span = ns_from_s(std::max(horizon, 1) * f.dt_s);
      return span < t1 ? gyro_.integrate(t1 - span, t1) : geometry::GyroIntegrator::Result{};
    };
    const auto rx = over(f.horizon_x);
    const auto ry = over(f.horizon_y);
    const auto r1 = over(1);
    rot.valid = rx.valid() && ry.valid() && r1.valid();
    if (rot.valid) {
      rot.dtheta_x_B_rad = rx.dtheta_B_rad;
      rot.dtheta_y_B_rad = ry.dtheta_B_rad;
      rot.w_B_rad_s = r1.dtheta_B_rad / f.dt_s;
    }
  }
  const bool armed = setpoint_.armed;
  const double g = config_.guidance.gravity_m_s2;
  const Eigen::Vector3d a_model = armed ? Eigen::Vector3d(-g * std::tan(setpoint_.pitch_rad), g * std::tan(setpoint_.roll_rad), 0.0)
                                        : Eigen::Vector3d::Zero();
  const VelocityEstimate& e = estimator_.update(f, rot, height_ref_m_, a_model, counters_);
  if (e.measured_x_C && e.measured_y_C) {
    have_good_flow_ = true;
    good_flow_rx_ns_ = now_ns;
  }
  if (e.height_source == HeightSource::kStereo) {
    have_stereo_ = true;
    stereo_rx_ns_ = now_ns;
    // Credible: the same frame matched well on both axes. Pressed onto the ground the cameras are
    // too close to match: stereo then returns anything (0.2 m ... 20 m in the simulator) at
    // quality 0, which must neither keep a landed vehicle "in the air" nor lift it off again.
    const float q_min = config_.estimator.min_quality;
    const bool credible = f.quality_x >= q_min && f.quality_y >= q_min;
    const bool descending = modes_.mode() == Mode::kLanding || modes_.mode() == Mode::kFailsafe;
    if (credible) {
      have_credible_stereo_ = true;
      credible_stereo_rx_ns_ = now_ns;
      credible_stereo_height_m_ = e.height_m;
      if (e.height_m >= config_.modes.land_disarm_height_m) low_stereo_seen_ = false;  // measurably up
    }
    if (descending && e.height_m < config_.modes.land_disarm_height_m) low_stereo_seen_ = true;
  }
  ++estimates_;
}

InputStatus Controller::on_reference(const ReferenceInput& r, std::uint64_t now_ns) {
  InputStatus s = InputStatus::kAccepted;
  if (!r.v_B_m_s.allFinite() || !std::isfinite(r.ttl_s) || !std::isfinite(r.age_s)) {
    s = InputStatus::kNonFinite;
  } else if (r.ttl_s <= 0.0) {
    s = InputStatus::kOutOfRange;
  } else if (holder_.empty() || !(holder_ == r.issuer)) {
    s = InputStatus::kNotHolder;
  } else if (r.age_s < -config_.modes.max_future_stamp_s) {
    s = InputStatus::kFromFuture;  // would otherwise hold back every later reference as out of order
  } else if (have_reference_ && r.seq == reference_seq_ && r.stamp_ns == reference_stamp_ns_) {
    s = InputStatus::kDuplicate;
  } else if (have_reference_ && r.stamp_ns < reference_stamp_ns_) {
    s = InputStatus::kOutOfOrder;
  } else if (std::min(r.ttl_s, config_.modes.max_reference_ttl_s) - std::max(r.age_s, 0.0) <= 0.0) {
    s = InputStatus::kExpired;
  }
  if (!counters_.reference.add(s)) return s;
  have_reference_ = true;
  reference_rx_ns_ = now_ns;
  link_rx_ns_ = now_ns;
  reference_seq_ = r.seq;
  reference_stamp_ns_ = r.stamp_ns;
  const double remaining = std::min(r.ttl_s, config_.modes.max_reference_ttl_s) - std::max(r.age_s, 0.0);
  reference_valid_until_ns_ = now_ns + ns_from_s(remaining);
  engage_grace_until_ns_ = 0;  // a real reference (and its TTL) takes over from the grace
  const auto& gc = config_.guidance;
  reference_B_m_s_ = Eigen::Vector3d(std::clamp(r.v_B_m_s.x(), -gc.max_speed_m_s, gc.max_speed_m_s),
                                     std::clamp(r.v_B_m_s.y(), -gc.max_speed_m_s, gc.max_speed_m_s),
                                     std::clamp(r.v_B_m_s.z(), -gc.max_climb_rate_m_s, gc.max_climb_rate_m_s));
  return s;
}

CommandResult Controller::finish_command(const CommandInput& c, CommandResult r, const char* reason) {
  have_command_ = true;
  command_seq_ = c.seq;
  command_stamp_ns_ = c.stamp_ns;
  command_issuer_.assign(c.issuer);
  command_result_ = r;
  command_reason_ = reason;
  if (r == CommandResult::kAccepted) ++counters_.command_accepted;
  else if (r == CommandResult::kInvalid) ++counters_.command_invalid;
  else if (r == CommandResult::kNotHolder) ++counters_.command_not_holder;
  else ++counters_.command_rejected;
  return r;
}

CommandResult Controller::on_command(const CommandInput& c, std::uint64_t now_ns, InputStatus* why) {
  InputStatus s = InputStatus::kAccepted;
  if (!std::isfinite(c.age_s)) s = InputStatus::kNonFinite;
  else if (c.kind < 0 || c.kind > static_cast<int>(kLastCommandKind)) s = InputStatus::kOutOfRange;
  else if (have_command_ && c.seq == command_seq_ && c.stamp_ns == command_stamp_ns_ && command_issuer_ == c.issuer) {
    s = InputStatus::kDuplicate;
  } else if (std::abs(c.age_s) > config_.modes.command_max_age_s) s = InputStatus::kExpired;
  if (why != nullptr) *why = s;
  if (s == InputStatus::kDuplicate) {  // a re-delivery: already handled and acknowledged
    ++counters_.command_invalid;
    ++counters_.command_duplicate;
    return CommandResult::kInvalid;
  }
  if (s != InputStatus::kAccepted) {
    const char* reason = s == InputStatus::kExpired ? "stamp too old or too far ahead (modes.command_max_age_s)"
                         : s == InputStatus::kOutOfRange ? "unknown command kind" : "non-finite stamp";
    return finish_command(c, CommandResult::kInvalid, reason);
  }
  const auto kind = static_cast<CommandKind>(c.kind);
  if (kind == CommandKind::kTakeControl) {
    if (c.issuer.empty()) return finish_command(c, CommandResult::kInvalid, "TAKE_CONTROL without an issuer");
    if (!(holder_ == c.issuer)) {
      holder_.assign(c.issuer);
      ++counters_.takeovers;
      // The previous holder's reference stops applying and its stamps no longer order the new one's.
      have_reference_ = false;
      reference_valid_until_ns_ = std::min(reference_valid_until_ns_, now_ns);
      engage_grace_until_ns_ = 0;
    }
    link_rx_ns_ = now_ns;
    return finish_command(c, CommandResult::kAccepted, "");
  }
  if (holder_.empty()) return finish_command(c, CommandResult::kNotHolder, "nobody holds control: TAKE_CONTROL first");
  if (!(holder_ == c.issuer)) return finish_command(c, CommandResult::kNotHolder, "another ground station holds control");
  link_rx_ns_ = now_ns;  // the holder is alive, whatever it asked
  const Mode before = modes_.mode();
  const CommandResult r = modes_.command(kind, health(now_ns), ground(now_ns));
  if (r != CommandResult::kAccepted) return finish_command(c, r, modes_.refusal());
  if (before == Mode::kDisarmed && modes_.mode() == Mode::kArmed) {
    height_ref_m_ = config_.guidance.hover_height_m;
    guidance_.reset();
  }
  if (kind == CommandKind::kEngage && now_ns >= reference_valid_until_ns_) {
    engage_grace_until_ns_ = now_ns + ns_from_s(config_.modes.engage_grace_s);
  }
  return finish_command(c, r, "");
}

Health Controller::health(std::uint64_t now_ns) const {
  Health h;
  h.flow_age_s = age_s(now_ns, flow_rx_ns_, have_flow_);
  h.imu_age_s = age_s(now_ns, imu_rx_ns_, have_imu_);
  h.good_flow_age_s = age_s(now_ns, good_flow_rx_ns_, have_good_flow_);
  h.stereo_age_s = age_s(now_ns, stereo_rx_ns_, have_stereo_);
  h.reference_fresh = (have_reference_ && now_ns < reference_valid_until_ns_) || now_ns < engage_grace_until_ns_;
  h.link_age_s = age_s(now_ns, link_rx_ns_, !holder_.empty());
  h.healthy_for_s = healthy_ ? age_s(now_ns, healthy_since_ns_, true) : 0.0;
  return h;
}

Eigen::Vector3d Controller::reference_in_force(std::uint64_t now_ns) const {
  if (modes_.mode() != Mode::kVelocity || !have_reference_ || now_ns >= reference_valid_until_ns_) {
    return Eigen::Vector3d::Zero();
  }
  return reference_B_m_s_;
}

Ground Controller::ground(std::uint64_t now_ns) const {
  const auto& mc = config_.modes;
  Ground g;
  g.touchdown = touchdown_;
  g.airborne = have_credible_stereo_ && age_s(now_ns, credible_stereo_rx_ns_, true) <= mc.flow_timeout_s &&
               credible_stereo_height_m_ > mc.land_disarm_height_m;
  g.descent_done = height_ref_at_zero_ && age_s(now_ns, height_ref_zero_since_ns_, true) >= mc.land_settle_s;
  return g;
}

void Controller::update_ground(std::uint64_t now_ns) {
  const auto& mc = config_.modes;
  const Mode mode = modes_.mode();
  const VelocityEstimate& e = estimator_.estimate();
  // Each signal alone is fooled by something: the reference at 0 by an altitude loop that lags
  // or cannot descend, a low stereo height by one bad match, a still estimate by a hover.
  const bool descending = mode == Mode::kLanding || mode == Mode::kFailsafe;
  if (!descending) low_stereo_seen_ = false;
  const bool idle = height_ref_at_zero_ && age_s(now_ns, height_ref_zero_since_ns_, true) >= mc.land_settle_s;
  const bool still = !e.valid || std::abs(e.v_B_m_s.z()) <= mc.touchdown_max_vz_m_s;  // no motion measured
  const bool candidate = descending && idle && low_stereo_seen_ && still;
  if (candidate && !touchdown_candidate_) touchdown_candidate_since_ns_ = now_ns;
  touchdown_candidate_ = candidate;
  touchdown_ = candidate && age_s(now_ns, touchdown_candidate_since_ns_, true) >= mc.touchdown_confirm_s;

  const bool healthy = modes_.fully_healthy(health(now_ns));
  if (healthy && !healthy_) healthy_since_ns_ = now_ns;
  healthy_ = healthy;
}

const AttitudeSetpoint& Controller::step(std::uint64_t now_ns) {
  double dt = 0.0;
  if (stepped_ && now_ns > last_step_ns_) dt = std::min(static_cast<double>(now_ns - last_step_ns_) * 1e-9, 0.1);
  stepped_ = true;
  last_step_ns_ = std::max(last_step_ns_, now_ns);
  process_pending(now_ns, false);  // past its wait: use what the IMU has

  const Mode before = modes_.mode();
  update_ground(now_ns);
  modes_.update(health(now_ns), ground(now_ns));
  const Mode mode = modes_.mode();
  if (before == Mode::kFailsafe && (mode == Mode::kHover || mode == Mode::kVelocity)) {
    // Out of a failsafe descent in the air: hold the height the vehicle is at, not the
    // reference that kept descending while the inputs were missing.
    if (ground(now_ns).airborne) {
      height_ref_m_ = std::clamp(credible_stereo_height_m_, config_.guidance.min_height_ref_m,
                                 config_.guidance.max_height_ref_m);
    }
  }
  const bool flying = mode == Mode::kVelocity || mode == Mode::kHover || mode == Mode::kLanding;
  const bool was_flying = last_mode_ == Mode::kVelocity || last_mode_ == Mode::kHover || last_mode_ == Mode::kLanding;
  if (flying && !was_flying) guidance_.reset();
  last_mode_ = mode;

  const auto& gc = config_.guidance;
  const auto& mc = config_.modes;
  AttitudeSetpoint sp;
  sp.source_stamp_ns = estimator_.estimate().source_stamp_ns;
  sp.armed = mode != Mode::kDisarmed;
  const Eigen::Vector3d v_ref = reference_in_force(now_ns);
  switch (mode) {
    case Mode::kVelocity:
      height_ref_m_ = std::clamp(height_ref_m_ - v_ref.z() * dt, gc.min_height_ref_m, gc.max_height_ref_m);
      break;
    case Mode::kLanding:
      height_ref_m_ = std::max(height_ref_m_ - mc.land_rate_m_s * dt, 0.0);
      break;
    case Mode::kFailsafe:
      // Descend while blind; with every input healthy again in the air (waiting out
      // recovery_healthy_s) hold instead, so that a recovery starts from where it was.
      if (!(mc.recover_in_air && healthy_ && ground(now_ns).airborne)) {
        height_ref_m_ = std::max(height_ref_m_ - mc.failsafe_descent_rate_m_s * dt, 0.0);
      }
      break;
    default:
      break;
  }
  if (flying) {
    const VelocityEstimate& e = estimator_.estimate();
    if (e.valid) {
      const auto out = guidance_.update(v_ref.head<2>(), e.v_B_m_s.head<2>(), dt);
      sp.roll_rad = out.roll_rad;
      sp.pitch_rad = out.pitch_rad;
    }  // else level: a transient without estimate; persistent ones end in a failsafe
  } else {
    guidance_.reset();
  }
  const bool at_zero = (mode == Mode::kLanding || mode == Mode::kFailsafe) && height_ref_m_ <= 0.0;
  if (at_zero && !height_ref_at_zero_) height_ref_zero_since_ns_ = now_ns;
  height_ref_at_zero_ = at_zero;
  sp.height_ref_m = height_ref_m_;
  sp.yaw_rate_rad_s = 0.0;
  if (!std::isfinite(sp.roll_rad) || !std::isfinite(sp.pitch_rad)) {  // defensive: never publish NaN
    sp.roll_rad = 0.0;
    sp.pitch_rad = 0.0;
    guidance_.reset();
  }
  setpoint_ = sp;
  return setpoint_;
}

Status Controller::status(std::uint64_t now_ns) const {
  Status s;
  s.mode = modes_.mode();
  s.reason = modes_.reason();
  auto age_or_never = [&](std::uint64_t t, bool ever) { return ever ? age_s(now_ns, t, true) : -1.0; };
  s.flow_age_s = age_or_never(flow_rx_ns_, have_flow_);
  s.imu_age_s = age_or_never(imu_rx_ns_, have_imu_);
  s.reference_age_s = age_or_never(reference_rx_ns_, have_reference_);
  s.last_command_seq = command_seq_;
  s.last_command_issuer = command_issuer_;
  s.last_command_result = command_result_;
  s.last_command_reason = command_reason_;
  s.any_command_handled = have_command_;
  s.holder = holder_;
  s.commands_refused = counters_.command_rejected + counters_.command_not_holder +
                       (counters_.command_invalid - counters_.command_duplicate);
  s.references_refused = counters_.reference.refused;
  s.touchdown = touchdown_;
  s.v_ref_B_m_s = reference_in_force(now_ns);
  return s;
}

}  // namespace edgeflight::controller
