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

CommandResult ModeMachine::refuse(CommandResult r, const char* why) {
  refusal_ = why;
  return r;
}

CommandResult ModeMachine::command(CommandKind kind, const Health& h, const Ground& g) {
  refusal_ = "";
  const bool disarmed = mode_ == Mode::kDisarmed;
  switch (kind) {
    case CommandKind::kTakeControl:
      return CommandResult::kAccepted;
    case CommandKind::kKill:
      // The one way to stop the motors in the air: the operator has decided a fall is better.
      enter(Mode::kDisarmed, FailsafeReason::kCommanded);
      return CommandResult::kAccepted;
    case CommandKind::kDisarm:
      // A disarm in the air drops the vehicle: only on the ground, else KILL. ARMED takes off to
      // the hover height, so ARMED counts as on the ground only while no credible stereo height
      // says otherwise.
      if (!(disarmed || (mode_ == Mode::kArmed && !g.airborne) || g.touchdown || g.descent_done)) {
        return refuse(CommandResult::kNotAllowed, "in the air (no touchdown detected): land first, or KILL");
      }
      enter(Mode::kDisarmed, disarmed || mode_ == Mode::kFailsafe ? reason_ : FailsafeReason::kNone);  // keep why
      return CommandResult::kAccepted;
    case CommandKind::kArm:
      if (!disarmed) return CommandResult::kAccepted;  // already armed: idempotent
      if (config_.require_healthy_to_arm && !inputs_alive(h)) {
        return refuse(CommandResult::kUnhealthy, "flow or IMU not fresh");
      }
      enter(Mode::kArmed, FailsafeReason::kNone);
      return CommandResult::kAccepted;
    case CommandKind::kEngage:
    case CommandKind::kHover: {
      if (disarmed) return refuse(CommandResult::kNotAllowed, "disarmed: ARM first");
      const Mode target = kind == CommandKind::kEngage ? Mode::kVelocity : Mode::kHover;
      if (mode_ == target && reason_ == FailsafeReason::kNone) return CommandResult::kAccepted;
      const bool needs_full = mode_ == Mode::kFailsafe || mode_ == Mode::kArmed || target == Mode::kVelocity;
      if (needs_full ? !fully_healthy(h) : !inputs_alive(h)) {
        return refuse(CommandResult::kUnhealthy, needs_full ? "inputs not fully healthy (flow, IMU, quality, height)"
                                                            : "flow or IMU not fresh");
      }
      enter(target, FailsafeReason::kNone);
      return CommandResult::kAccepted;
    }
    case CommandKind::kLand:
      if (disarmed) return refuse(CommandResult::kNotAllowed, "disarmed");
      if (mode_ == Mode::kFailsafe) return CommandResult::kAccepted;  // already descending
      enter(Mode::kLanding, FailsafeReason::kNone);
      return CommandResult::kAccepted;
  }
  return refuse(CommandResult::kInvalid, "unknown command");
}

void ModeMachine::update(const Health& h, const Ground& g) {
  const bool link_lost = !(h.link_age_s <= config_.link_loss_land_s);
  switch (mode_) {
    case Mode::kDisarmed:
      return;
    case Mode::kFailsafe:
      if (g.touchdown) {
        mode_ = Mode::kDisarmed;  // keep the reason visible until the next ARM
      } else if (config_.recover_in_air && g.airborne && h.healthy_for_s >= config_.recovery_healthy_s &&
                 fully_healthy(h)) {
        enter(Mode::kHover, FailsafeReason::kNone);
        ++recoveries_;
      }
      return;
    case Mode::kLanding:
      if (g.touchdown) {
        enter(Mode::kDisarmed, reason_ == FailsafeReason::kLinkLost ? reason_ : FailsafeReason::kNone);
        return;
      }
      break;
    case Mode::kArmed:
      if (link_lost) {  // nobody in control: on the ground stop the motors, in the air land
        enter(g.airborne ? Mode::kLanding : Mode::kDisarmed, FailsafeReason::kLinkLost);
        if (g.airborne) ++link_loss_landings_;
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
  if (flight && link_lost) {
    enter(Mode::kLanding, FailsafeReason::kLinkLost);
    ++link_loss_landings_;
  } else if (mode_ == Mode::kVelocity && !h.reference_fresh) {
    enter(Mode::kHover, FailsafeReason::kReferenceStale);
    ++link_loss_hovers_;
  } else if (mode_ == Mode::kHover && reason_ == FailsafeReason::kReferenceStale && h.reference_fresh &&
             config_.resume_on_reference) {
    enter(Mode::kVelocity, FailsafeReason::kNone);
  }
}

}  // namespace edgeflight::controller
