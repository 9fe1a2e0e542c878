#include "edgeflight/console/types.hpp"

namespace edgeflight::console {

std::string_view to_string(FlightMode m) {
  switch (m) {
    case FlightMode::kDisarmed: return "DISARMED";
    case FlightMode::kArmed: return "ARMED";
    case FlightMode::kVelocity: return "VELOCITY";
    case FlightMode::kHover: return "HOVER";
    case FlightMode::kLanding: return "LANDING";
    case FlightMode::kFailsafe: return "FAILSAFE";
    case FlightMode::kUnknown: break;
  }
  return "UNKNOWN";
}

std::string_view to_string(FailsafeReason r) {
  switch (r) {
    case FailsafeReason::kNone: return "NONE";
    case FailsafeReason::kFlowStale: return "FLOW_STALE";
    case FailsafeReason::kImuStale: return "IMU_STALE";
    case FailsafeReason::kReferenceStale: return "REFERENCE_STALE";
    case FailsafeReason::kLowQuality: return "LOW_QUALITY";
    case FailsafeReason::kHeightInvalid: return "HEIGHT_INVALID";
    case FailsafeReason::kCommanded: return "COMMANDED";
    case FailsafeReason::kUnknown: break;
  }
  return "UNKNOWN";
}

std::string_view to_string(NodeState s) {
  switch (s) {
    case NodeState::kStarting: return "STARTING";
    case NodeState::kActive: return "ACTIVE";
    case NodeState::kDegraded: return "DEGRADED";
    case NodeState::kStopping: return "STOPPING";
    case NodeState::kUnknown: break;
  }
  return "UNKNOWN";
}

}  // namespace edgeflight::console
