#pragma once
// Flight-mode machine. Pure logic: health and ground contact in, mode and reason out.
//
//   DISARMED --ARM--> ARMED --ENGAGE--> VELOCITY <--ENGAGE-- HOVER
//   ARMED / VELOCITY / LANDING --HOVER--> HOVER;   ARMED / VELOCITY / HOVER --LAND--> LANDING
//   LANDING / FAILSAFE --touchdown--> DISARMED
//   DISARM: only on the ground (DISARMED, ARMED while not airborne, touchdown detected, or the
//           height reference at 0 for land_settle_s after a blind descent); else NOT_ALLOWED
//   any --KILL--> DISARMED (reason COMMANDED): the emergency stop, also in the air
//   VELOCITY --reference TTL expired--> HOVER (reason REFERENCE_STALE: a dead ground link hovers)
//   VELOCITY / HOVER --holder silent > link_loss_land_s--> LANDING (reason LINK_LOST)
//   ARMED --holder silent > link_loss_land_s--> DISARMED on the ground, LANDING when airborne
//   armed modes --flow / IMU stale--> FAILSAFE (level, descend, disarm at touchdown)
//   VELOCITY / HOVER --no usable flow / no valid stereo height for too long--> FAILSAFE
//   FAILSAFE --every input healthy for recovery_healthy_s, in the air--> HOVER (recover_in_air)
// FAILSAFE is otherwise latched: KILL, touchdown, or ENGAGE / HOVER with every input healthy.
// ARM needs fresh flow and IMU (configurable); ENGAGE and HOVER-from-ARMED need full health.
// Quality and height failsafes are not armed in ARMED / LANDING (on or near the ground stereo fails).
// Who may command (the control holder) is the Controller's business, not this machine's.

#include <cstdint>
#include <limits>

#include "edgeflight/controller/config.hpp"
#include "edgeflight/controller/types.hpp"

namespace edgeflight::controller {

struct Health {
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  double flow_age_s = kNever;        // since the last flow result
  double imu_age_s = kNever;         // since the last IMU sample
  double good_flow_age_s = kNever;   // since the last frame that measured both image axes
  double stereo_age_s = kNever;      // since the last valid stereo height
  bool reference_fresh = false;      // a reference (or the engage grace) is in force
  double link_age_s = kNever;        // since the last accepted reference / command of the holder
  double healthy_for_s = 0.0;        // every input healthy (fully_healthy) for this long without a break
};

// What the Controller knows about ground contact (see Controller::step for the signals).
struct Ground {
  bool touchdown = false;     // on the ground, from more than one signal, confirmed over time
  bool airborne = false;      // a fresh stereo height above modes.land_disarm_height_m
  bool descent_done = false;  // height reference at 0 for modes.land_settle_s (a blind descent ended)
};

class ModeMachine {
 public:
  explicit ModeMachine(const ModeConfig& config);  // validates

  // TAKE_CONTROL is accepted without a change of mode.
  CommandResult command(CommandKind kind, const Health& health, const Ground& ground);
  // Failsafes, TTL hover, link-loss landing, touchdown, recovery.
  void update(const Health& health, const Ground& ground);

  Mode mode() const { return mode_; }
  FailsafeReason reason() const { return reason_; }
  std::uint64_t failsafe_entries() const { return failsafes_; }
  std::uint64_t link_loss_hovers() const { return link_loss_hovers_; }
  std::uint64_t link_loss_landings() const { return link_loss_landings_; }
  std::uint64_t recoveries() const { return recoveries_; }
  // Why the last command() did not accept (static text), empty when it did.
  const char* refusal() const { return refusal_; }

  bool inputs_alive(const Health& h) const;  // flow and IMU fresh
  bool fully_healthy(const Health& h) const; // plus usable flow and valid height recently

 private:
  FailsafeReason failure(const Health& h, bool flight_checks) const;
  void enter(Mode m, FailsafeReason r);
  CommandResult refuse(CommandResult r, const char* why);

  ModeConfig config_;
  Mode mode_ = Mode::kDisarmed;
  FailsafeReason reason_ = FailsafeReason::kNone;
  std::uint64_t failsafes_ = 0;
  std::uint64_t link_loss_hovers_ = 0;
  std::uint64_t link_loss_landings_ = 0;
  std::uint64_t recoveries_ = 0;
  const char* refusal_ = "";
};

}  // namespace edgeflight::controller
