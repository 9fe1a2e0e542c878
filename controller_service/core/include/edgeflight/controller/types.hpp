#pragma once
// Plain data in and out of the controller core. Two time bases, never mixed:
//  - sensor stamps (`*stamp_ns`): the clock the camera and IMU are stamped with (frame <-> gyro
//    integration, filter intervals);
//  - `now_ns` arguments: a monotonic receiver clock for ages, time-outs and TTLs.
// Sign conventions (DESIGN.md): image x right, y down; flow +x = content moved toward +x;
// body B forward-right-down; velocities are of the vehicle, expressed in B.

#include <cstdint>

#include <Eigen/Core>

#include "edgeflight/commands/command_kind.hpp"

namespace edgeflight::controller {

enum class Mode : std::uint8_t { kDisarmed, kArmed, kVelocity, kHover, kLanding, kFailsafe };
enum class FailsafeReason : std::uint8_t {
  kNone,
  kFlowStale,
  kImuStale,
  kReferenceStale,  // reported with Mode::kHover: a dead ground link is not a failsafe
  kLowQuality,
  kHeightInvalid,
  kCommanded,       // reserved (no command raises it yet)
};
using commands::CommandKind;

const char* to_string(Mode m);
const char* to_string(FailsafeReason r);
using commands::to_string;  // CommandKind

// Why an input was (not) used.
enum class InputStatus : std::uint8_t {
  kAccepted,
  kNonFinite,   // NaN / Inf somewhere: malformed
  kOutOfRange,  // finite but impossible (negative TTL, unknown enum, dt <= 0 ...): malformed
  kOutOfOrder,  // stamp not newer than the last accepted one: dropped
  kExpired,     // older than its TTL / max age on arrival: dropped
  kDuplicate,   // same seq and stamp as the last one: dropped (re-delivery)
};
const char* to_string(InputStatus s);
inline bool is_malformed(InputStatus s) { return s == InputStatus::kNonFinite || s == InputStatus::kOutOfRange; }

enum class CommandResult : std::uint8_t {
  kAccepted,
  kNotAllowed,  // not allowed in the current mode
  kUnhealthy,   // inputs not healthy enough (ARM / ENGAGE / recovery from FAILSAFE)
  kInvalid,     // malformed, stale or duplicate (see InputStatus)
};
const char* to_string(CommandResult r);

struct ImuInput {
  std::uint64_t stamp_ns = 0;
  Eigen::Vector3d w_B_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_B_m_s2 = Eigen::Vector3d::Zero();
  bool accel_valid = false;
};

// One EdgeFlow result (raw flow incl. rotation, per frame over the horizon used).
struct FlowInput {
  std::uint64_t source_stamp_ns = 0;  // stamp of the frame (sensor clock)
  float flow_x_px = 0.f;
  float flow_y_px = 0.f;
  float div_x = 0.f;                  // slope of displacement along x [1/frame]
  float div_y = 0.f;
  float height_m = 0.f;               // stereo depth along the optical axis
  bool height_valid = false;
  float quality_x = 0.f;
  float quality_y = 0.f;
  int horizon_x = 1;                  // frames between the compared histograms
  int horizon_y = 1;
  double dt_s = 0.0;                  // per-frame interval over the horizon
};

struct ReferenceInput {
  std::uint32_t seq = 0;
  std::uint64_t stamp_ns = 0;         // sender clock
  Eigen::Vector3d v_B_m_s = Eigen::Vector3d::Zero();  // z down: +z = descend (moves the height reference)
  double ttl_s = 0.0;
  double age_s = 0.0;                 // receiver wall clock - stamp at reception (transit + skew)
};

struct CommandInput {
  std::uint32_t seq = 0;
  std::uint64_t stamp_ns = 0;
  int kind = 0;                       // CommandKind as integer: unknown values are rejected
  double age_s = 0.0;                 // as for ReferenceInput
};

enum class HeightSource : std::uint8_t { kStereo, kHeldStereo, kSetpoint };
const char* to_string(HeightSource s);

struct VelocityEstimate {
  std::uint64_t source_stamp_ns = 0;
  Eigen::Vector3d v_B_m_s = Eigen::Vector3d::Zero();      // filtered
  Eigen::Vector3d v_raw_B_m_s = Eigen::Vector3d::Zero();  // from this frame alone (0 where not measured)
  Eigen::Vector2d flow_rot_px = Eigen::Vector2d::Zero();  // rotation part removed [px/frame]
  Eigen::Vector2d flow_trans_px = Eigen::Vector2d::Zero();  // de-rotated flow [px/frame]
  double height_m = 0.0;              // height used
  HeightSource height_source = HeightSource::kSetpoint;
  float quality = 0.f;                // min of the two axes' qualities, 0 if an axis was not used
  bool measured_x_C = false;          // image x axis gave a measurement this frame
  bool measured_y_C = false;
  bool rotation_valid = false;        // gyro covered the frame interval
  bool valid = false;                 // filter initialised and not stale
};

struct AttitudeSetpoint {
  std::uint64_t source_stamp_ns = 0;  // frame stamp of the estimate it used (0: none yet)
  double roll_rad = 0.0;              // about x_B; + = right side down -> accelerates toward +y_B
  double pitch_rad = 0.0;             // about y_B; + = nose up -> accelerates toward -x_B
  double yaw_rate_rad_s = 0.0;
  double height_ref_m = 0.0;
  bool armed = false;
};

struct Status {
  Mode mode = Mode::kDisarmed;
  FailsafeReason reason = FailsafeReason::kNone;
  double flow_age_s = -1.0;           // -1: never received
  double imu_age_s = -1.0;
  double reference_age_s = -1.0;
  std::uint32_t last_command_seq = 0;  // last ACCEPTED command
  bool any_command_accepted = false;
  Eigen::Vector3d v_ref_B_m_s = Eigen::Vector3d::Zero();  // reference in force (0 outside VELOCITY)
};

// Per input kind: accepted, malformed (non-finite / out of range), dropped (the rest).
struct InputTally {
  std::uint64_t accepted = 0, malformed = 0, dropped = 0;
  bool add(InputStatus s) {
    if (s == InputStatus::kAccepted) ++accepted;
    else if (is_malformed(s)) ++malformed;
    else ++dropped;
    return s == InputStatus::kAccepted;
  }
};

struct Counters {
  InputTally imu, flow, reference;
  std::uint64_t command_accepted = 0, command_rejected = 0, command_invalid = 0;
  std::uint64_t rotation_invalid = 0;      // frames the gyro could not de-rotate (not measured)
  std::uint64_t axis_low_quality = 0;      // axis measurements skipped for quality / range
  std::uint64_t innovation_rejected = 0;
  std::uint64_t filter_resets = 0;
  std::uint64_t failsafes = 0;             // entries into FAILSAFE
  std::uint64_t link_loss_hovers = 0;      // VELOCITY -> HOVER for reference TTL
};

}  // namespace edgeflight::controller
