#pragma once
// Flight-mode machine. Pure logic: health in, mode and reason out.
//
//   DISARMED --ARM--> ARMED --ENGAGE--> VELOCITY <--ENGAGE-- HOVER
//   ARMED / VELOCITY / LANDING --HOVER--> HOVER;   ARMED / VELOCITY / HOVER --LAND--> LANDING
//   LANDING / FAILSAFE --landed--> DISARMED;       any --DISARM--> DISARMED
//   VELOCITY --reference TTL expired--> HOVER (reason REFERENCE_STALE: a dead ground link hovers)
//   armed modes --flow / IMU stale--> FAILSAFE (level, descend, disarm when landed)
//   VELOCITY / HOVER --no usable flow / no valid stereo height for too long--> FAILSAFE
// FAILSAFE is latched: only DISARM, or ENGAGE / HOVER with every input healthy again, leave it.
// ARM needs fresh flow and IMU (configurable); ENGAGE and HOVER-from-ARMED need full health.
// Quality and height failsafes are not armed in ARMED / LANDING (on or near the ground stereo fails).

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
};

class ModeMachine {
 public:
  explicit ModeMachine(const ModeConfig& config);  // validates

  CommandResult command(CommandKind kind, const Health& health);
  // Failsafes, TTL hover, landing completion. `landed` only matters in LANDING / FAILSAFE.
  void update(const Health& health, bool landed);

  Mode mode() const { return mode_; }
  FailsafeReason reason() const { return reason_; }
  std::uint64_t failsafe_entries() const { return failsafes_; }
  std::uint64_t link_loss_hovers() const { return link_loss_hovers_; }

  bool inputs_alive(const Health& h) const;  // flow and IMU fresh
  bool fully_healthy(const Health& h) const; // plus usable flow and valid height recently

 private:
  FailsafeReason failure(const Health& h, bool flight_checks) const;
  void enter(Mode m, FailsafeReason r);

  ModeConfig config_;
  Mode mode_ = Mode::kDisarmed;
  FailsafeReason reason_ = FailsafeReason::kNone;
  std::uint64_t failsafes_ = 0;
  std::uint64_t link_loss_hovers_ = 0;
};

}  // namespace edgeflight::controller
