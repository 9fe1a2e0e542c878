#include "edgeflight/controller/mode_machine.hpp"

namespace edgeflight::controller {

ModeMachine::ModeMachine(const ModeConfig& config) : config_(config) { config_.validate(); }

bool ModeMachine::inputs_alive(const Health& h) const {
  return h.flow_age_s <= config_.flow_timeout_s && h.imu_age_s <= config_.imu_timeout_s;
}

bool ModeMachine::fully_healthy(const Health& h) const { return failure(h, true) == FailsafeReason::kNone; }

FailsafeReason ModeMachine::failure(const Health& h, bool flight_checks) const {
  // Most fundamental first: without IMU nothing can be de-rotated, without flow nothing measured.
  if (!(h.imu_age_s <= config_.imu_timeout_s)) return FailsafeReason::kImuStale;
  if (!(h.flow_age_s <= config_.flow_timeout_s)) return FailsafeReason::kFlowStale;
  if (flight_checks) {
    if (!(h.stereo_age_s <= config_.height_invalid_timeout_s)) return FailsafeReason::kHeightInvalid;
    if (!(h.good_flow_age_s <= config_.low_quality_timeout_s)) return FailsafeReason::kLowQuality;
  }
  return FailsafeReason::kNone;
}

void ModeMachine::enter(Mode m, FailsafeReason r) {
  if (m == Mode::kFailsafe && mode_ != Mode::kFailsafe) ++failsafes_;
  mode_ = m;
  reason_ = r;
}

CommandResult ModeMachine::command(CommandKind kind, const Health& h) {
  const bool disarmed = mode_ == Mode::kDisarmed;
  switch (kind) {
    case CommandKind::kDisarm:
      enter(Mode::kDisarmed, FailsafeReason::kNone);
      return CommandResult::kAccepted;
    case CommandKind::kArm:
      if (!disarmed) return CommandResult::kAccepted;  // already armed: idempotent
      if (config_.require_healthy_to_arm && !inputs_alive(h)) return CommandResult::kUnhealthy;
      enter(Mode::kArmed, FailsafeReason::kNone);
      return CommandResult::kAccepted;
    case CommandKind::kEngage:
    case CommandKind::kHover: {
      if (disarmed) return CommandResult::kNotAllowed;
      const Mode target = kind == CommandKind::kEngage ? Mode::kVelocity : Mode::kHover;
      if (mode_ == target && reason_ == FailsafeReason::kNone) return CommandResult::kAccepted;
      const bool needs_full = mode_ == Mode::kFailsafe || mode_ == Mode::kArmed || target == Mode::kVelocity;
      if (needs_full ? !fully_healthy(h) : !inputs_alive(h)) return CommandResult::kUnhealthy;
      enter(target, FailsafeReason::kNone);
      return CommandResult::kAccepted;
    }
    case CommandKind::kLand:
      if (disarmed) return CommandResult::kNotAllowed;
      if (mode_ == Mode::kFailsafe) return CommandResult::kAccepted;  // already descending
      enter(Mode::kLanding, FailsafeReason::kNone);
      return CommandResult::kAccepted;
  }
  return CommandResult::kInvalid;
}

void ModeMachine::update(const Health& h, bool landed) {
  switch (mode_) {
    case Mode::kDisarmed:
      return;
    case Mode::kFailsafe:
      if (landed) mode_ = Mode::kDisarmed;  // keep the reason visible until the next ARM
      return;
    case Mode::kLanding:
      if (landed) {
        enter(Mode::kDisarmed, FailsafeReason::kNone);
        return;
      }
      break;
    default:
      break;
  }
  const bool flight = mode_ == Mode::kVelocity || mode_ == Mode::kHover;
  if (const FailsafeReason r = failure(h, flight); r != FailsafeReason::kNone) {
    enter(Mode::kFailsafe, r);
    return;
  }
  if (mode_ == Mode::kVelocity && !h.reference_fresh) {
    enter(Mode::kHover, FailsafeReason::kReferenceStale);
    ++link_loss_hovers_;
  } else if (mode_ == Mode::kHover && reason_ == FailsafeReason::kReferenceStale && h.reference_fresh &&
             config_.resume_on_reference) {
    enter(Mode::kVelocity, FailsafeReason::kNone);
  }
}

}  // namespace edgeflight::controller
