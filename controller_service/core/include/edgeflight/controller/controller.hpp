#pragma once
// The controller core: everything between EdgeFlow results and attitude set-points, without DDS,
// logging or clocks. The node calls
//   on_imu / on_flow / on_reference / on_command  as inputs arrive (each returns why it was or
//                                                  was not used; rejected inputs change nothing),
//                                                  a flow result whose frame stamp the IMU does not
//                                                  cover yet waits (gyro.max_wait_s) for it;
//   estimate_count()                               grows by one per processed flow result (the
//                                                  node publishes the estimate when it changes),
//   step(now)                                      on every flow result and at a fixed rate, so
//                                                  failsafes act even when inputs stop,
//   status(now), estimate(), counters()            for publication.
// Command authority: the vehicle obeys one ground station, the control holder. TAKE_CONTROL makes
// its issuer the holder (at any time: an explicit take-over, visible in the status); every other
// command and every reference must come from the holder or is refused (NOT_HOLDER) and counted.
// References stamped more than modes.max_future_stamp_s ahead are refused, so that none can hold
// back the holder's later ones; a take-over restarts the reference ordering. The status
// acknowledges the last command handled with its issuer, seq, result and reason.
// Ground contact (step): touchdown = LANDING / FAILSAFE with, for touchdown_confirm_s without a
// break, (1) the height reference at 0 for modes.land_settle_s (thrust commanded to idle), (2) a
// stereo height below modes.land_disarm_height_m seen during the descent and no credible one
// above it since (credible: the frame matched on both axes; near the ground stereo returns
// anything at quality 0), (3) no vertical motion (|v_z| <= touchdown_max_vz_m_s when the
// estimate is valid). Airborne (for recovery) = a fresh credible stereo height above it.
// `now_ns` is a monotonic receiver clock (ages, TTLs); sample stamps are sensor time (gyro
// integration between frame stamps, filter intervals). Deterministic; no allocation after
// construction; never throws after construction; outputs are always finite.

#include <cstdint>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/controller/config.hpp"
#include "edgeflight/controller/guidance.hpp"
#include "edgeflight/geometry/gyro_integrator.hpp"
#include "edgeflight/controller/mode_machine.hpp"
#include "edgeflight/controller/types.hpp"
#include "edgeflight/controller/velocity_estimator.hpp"

namespace edgeflight::controller {

class Controller {
 public:
  explicit Controller(const ControllerConfig& config);  // validates (std::invalid_argument)

  InputStatus on_imu(const ImuInput& imu, std::uint64_t now_ns);
  InputStatus on_flow(const FlowInput& flow, std::uint64_t now_ns);
  InputStatus on_reference(const ReferenceInput& ref, std::uint64_t now_ns);
  // kInvalid with `why` set for malformed / stale / duplicate commands.
  CommandResult on_command(const CommandInput& cmd, std::uint64_t now_ns, InputStatus* why = nullptr);

  const AttitudeSetpoint& step(std::uint64_t now_ns);

  Status status(std::uint64_t now_ns) const;
  Health health(std::uint64_t now_ns) const;
  const VelocityEstimate& estimate() const { return estimator_.estimate(); }
  std::uint64_t estimate_count() const { return estimates_; }
  bool flow_pending() const { return pending_; }
  const AttitudeSetpoint& setpoint() const { return setpoint_; }
  const Counters& counters() const;
  Mode mode() const { return modes_.mode(); }
  FailsafeReason reason() const { return modes_.reason(); }
  const ControllerConfig& config() const { return config_; }
  const geometry::CameraModel& camera() const { return camera_; }

 private:
  void process_flow(const FlowInput& f, std::uint64_t now_ns);
  void process_pending(std::uint64_t now_ns, bool deadline);
  Eigen::Vector3d reference_in_force(std::uint64_t now_ns) const;
  void update_ground(std::uint64_t now_ns);
  Ground ground(std::uint64_t now_ns) const;
  CommandResult finish_command(const CommandInput& c, CommandResult r, const char* reason);
  static double age_s(std::uint64_t now_ns, std::uint64_t then_ns, bool ever);

  ControllerConfig config_;
  geometry::CameraModel camera_;
  geometry::GyroIntegrator gyro_;
  VelocityEstimator estimator_;
  Guidance guidance_;
  ModeMachine modes_;
  mutable Counters counters_;

  // Input bookkeeping (receiver clock unless named *_stamp_ns).
  bool have_imu_ = false, have_flow_ = false, have_good_flow_ = false, have_stereo_ = false;
  std::uint64_t imu_rx_ns_ = 0, flow_rx_ns_ = 0, good_flow_rx_ns_ = 0, stereo_rx_ns_ = 0;
  std::uint64_t last_flow_stamp_ns_ = 0;
  bool pending_ = false;               // a flow result waiting for the IMU to cover its stamp
  FlowInput pending_flow_;
  geometry::CoverageWait wait_{0, 0};            // how long it has waited (set from gyro.max_wait_s)
  std::uint64_t estimates_ = 0;
  bool have_reference_ = false;
  std::uint64_t reference_rx_ns_ = 0;
  std::uint32_t reference_seq_ = 0;
  std::uint64_t reference_stamp_ns_ = 0;
  std::uint64_t reference_valid_until_ns_ = 0;
  std::uint64_t engage_grace_until_ns_ = 0;
  Eigen::Vector3d reference_B_m_s_ = Eigen::Vector3d::Zero();
  // Authority and the acknowledgement of the last command handled.
  Issuer holder_;
  std::uint64_t link_rx_ns_ = 0;       // last accepted reference / command of the holder
  bool have_command_ = false;
  std::uint32_t command_seq_ = 0;
  std::uint64_t command_stamp_ns_ = 0;
  Issuer command_issuer_;
  CommandResult command_result_ = CommandResult::kAccepted;
  const char* command_reason_ = "";

  // Ground contact and health over time.
  bool have_credible_stereo_ = false;  // valid stereo in a frame that matched on both axes
  std::uint64_t credible_stereo_rx_ns_ = 0;
  double credible_stereo_height_m_ = 0.0;
  bool low_stereo_seen_ = false;       // while descending, stereo below land_disarm_height_m since the last credible higher one
  bool touchdown_candidate_ = false, touchdown_ = false;
  std::uint64_t touchdown_candidate_since_ns_ = 0;
  bool healthy_ = false;
  std::uint64_t healthy_since_ns_ = 0;

  // Step state.
  bool stepped_ = false;
  std::uint64_t last_step_ns_ = 0;
  double height_ref_m_ = 0.0;
  bool height_ref_at_zero_ = false;
  std::uint64_t height_ref_zero_since_ns_ = 0;
  Mode last_mode_ = Mode::kDisarmed;
  AttitudeSetpoint setpoint_;
};

}  // namespace edgeflight::controller
