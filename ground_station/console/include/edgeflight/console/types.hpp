#pragma once
// Plain mirrors of the IDL messages the console shows, so that the console core is testable
// without DDS. The DDS adapter (console_node) converts; unknown enum values become kUnknown
// instead of being cast blindly, so a newer vehicle never makes the console print garbage.
#include <cstdint>
#include <string>
#include <string_view>

#include "edgeflight/commands/command_kind.hpp"

namespace edgeflight::console {

enum class FlightMode : std::uint8_t { kDisarmed, kArmed, kVelocity, kHover, kLanding, kFailsafe, kUnknown };
enum class FailsafeReason : std::uint8_t {
  kNone, kFlowStale, kImuStale, kReferenceStale, kLowQuality, kHeightInvalid, kCommanded, kUnknown
};
enum class NodeState : std::uint8_t { kStarting, kActive, kDegraded, kStopping, kUnknown };
using commands::CommandKind;

std::string_view to_string(FlightMode m);      // "DISARMED", "VELOCITY", ...
std::string_view to_string(FailsafeReason r);  // "NONE", "FLOW_STALE", ...
std::string_view to_string(NodeState s);       // "STARTING", "ACTIVE", ...
using commands::to_string;     // CommandKind: "ARM", "DISARM", "ENGAGE", "HOVER", "LAND"
using commands::parse_command;  // lower-case script names: arm, disarm, engage, hover, land

struct HeartbeatSample {
  std::string vehicle;
  std::string node;
  std::string host;
  std::uint32_t pid = 0;
  NodeState state = NodeState::kUnknown;
  double uptime_s = 0.0;
  std::uint64_t received = 0;
  std::uint64_t dropped = 0;
  std::uint64_t malformed = 0;
  std::string detail;
};

struct StatusSample {
  std::uint32_t seq = 0;
  FlightMode mode = FlightMode::kUnknown;
  FailsafeReason failsafe = FailsafeReason::kNone;
  double flow_age_s = 0.0;       // controller's view of its inputs; +inf = never received
  double imu_age_s = 0.0;
  double reference_age_s = 0.0;
  std::uint32_t last_command_seq = 0;
  double v_ref_B_m_s[3] = {0.0, 0.0, 0.0};  // reference in force on the vehicle
};

struct VelocitySample {
  std::uint32_t seq = 0;
  double v_B_m_s[3] = {0.0, 0.0, 0.0};
  double height_m = 0.0;
  float quality = 0.f;
  bool valid = false;
};

struct TruthSample {
  double v_B_m_s[3] = {0.0, 0.0, 0.0};
  double height_m = 0.0;
  bool velocity_valid = false;
};

struct FlowSample {
  float height_m = 0.f;
  bool height_valid = false;
  float quality_x = 0.f;
  float quality_y = 0.f;
  int horizon_x = 0;
  int horizon_y = 0;
};

// What the console sends; the adapter turns these into msg::Command / msg::VelocityReference.
struct OutCommand {
  std::string vehicle;
  std::uint32_t seq = 0;
  CommandKind kind = CommandKind::kHover;
  int attempt = 1;  // 1 for the first send; retries repeat the seq (and the adapter the stamp)
};

struct OutReference {
  std::string vehicle;
  std::uint32_t seq = 0;
  double vx_m_s = 0.0;  // body x, forward
  double vy_m_s = 0.0;  // body y, right
  double ttl_s = 0.5;
};

}  // namespace edgeflight::console
