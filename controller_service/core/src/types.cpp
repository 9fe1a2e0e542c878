#include "edgeflight/controller/types.hpp"

namespace edgeflight::controller {

const char* to_string(Mode m) {
  switch (m) {
    case Mode::kDisarmed: return "DISARMED";
    case Mode::kArmed: return "ARMED";
    case Mode::kVelocity: return "VELOCITY";
    case Mode::kHover: return "HOVER";
    case Mode::kLanding: return "LANDING";
    case Mode::kFailsafe: return "FAILSAFE";
  }
  return "?";
}

const char* to_string(FailsafeReason r) {
  switch (r) {
    case FailsafeReason::kNone: return "none";
    case FailsafeReason::kFlowStale: return "flow_stale";
    case FailsafeReason::kImuStale: return "imu_stale";
    case FailsafeReason::kReferenceStale: return "reference_stale";
    case FailsafeReason::kLowQuality: return "low_quality";
    case FailsafeReason::kHeightInvalid: return "height_invalid";
    case FailsafeReason::kCommanded: return "commanded";
  }
  return "?";
}

const char* to_string(InputStatus s) {
  switch (s) {
    case InputStatus::kAccepted: return "accepted";
    case InputStatus::kNonFinite: return "non_finite";
    case InputStatus::kOutOfRange: return "out_of_range";
    case InputStatus::kOutOfOrder: return "out_of_order";
    case InputStatus::kExpired: return "expired";
    case InputStatus::kDuplicate: return "duplicate";
  }
  return "?";
}

const char* to_string(CommandResult r) {
  switch (r) {
    case CommandResult::kAccepted: return "accepted";
    case CommandResult::kNotAllowed: return "not_allowed";
    case CommandResult::kUnhealthy: return "unhealthy";
    case CommandResult::kInvalid: return "invalid";
  }
  return "?";
}

const char* to_string(HeightSource s) {
  switch (s) {
    case HeightSource::kStereo: return "stereo";
    case HeightSource::kHeldStereo: return "held_stereo";
    case HeightSource::kSetpoint: return "setpoint";
  }
  return "?";
}

}  // namespace edgeflight::controller
