#pragma once
// The controller core: everything between EdgeFlow results and attitude set-points, without DDS,
// logging or clocks. The node calls
//   on_imu / on_flow / on_reference / on_command  as inputs arrive (each returns why it was or
//                                                  was not used; rejected inputs change nothing);
//                                                  a flow result carries the body rotation over its
//                                                  horizons (edgeflow_service integrated the gyro)
//                                                  and is processed at once; the IMU only feeds the
//                                                  IMU-stale failsafe and the ARM health check;
//   estimate_count()                               grows by one per processed flow result (the
//                                                  node publishes the estimate when it changes),
//   step(now)                                      on every flow result and at a fixed rate, so
//                                                  failsafes act even when inputs stop,
//   status(now), estimate(), counters()            for publication.
// `now_ns` is a monotonic receiver clock (ages, TTLs); sample stamps are sensor time (filter
// intervals, ordering). Deterministic; no allocation after construction; never throws after
// construction; outputs are always finite.

#include <cstdint>

#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/controller/config.hpp"
#include "edgeflight/controller/guidance.hpp"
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
  const AttitudeSetpoint& setpoint() const { return setpoint_; }
  const Counters& counters() const;
  Mode mode() const { return modes_.mode(); }
  FailsafeReason reason() const { return modes_.reason(); }
  const ControllerConfig& config() const { return config_; }
  const geometry::CameraModel& camera() const { return camera_; }

 private:
  void process_flow(const FlowInput& f, std::uint64_t now_ns);
  Eigen::Vector3d reference_in_force(std::uint64_t now_ns) const;
  bool landed(std::uint64_t now_ns) const;
  static double age_s(std::uint64_t now_ns, std::uint64_t then_ns, bool ever);

  ControllerConfig config_;
  geometry::CameraModel camera_;
  VelocityEstimator estimator_;
  Guidance guidance_;
  ModeMachine modes_;
  mutable Counters counters_;

  // Input bookkeeping (receiver clock unless named *_stamp_ns).
  bool have_imu_ = false, have_flow_ = false, have_good_flow_ = false, have_stereo_ = false;
  std::uint64_t imu_rx_ns_ = 0, flow_rx_ns_ = 0, good_flow_rx_ns_ = 0, stereo_rx_ns_ = 0;
  std::uint64_t last_flow_stamp_ns_ = 0;
  std::uint64_t last_imu_stamp_ns_ = 0;
  std::uint64_t estimates_ = 0;
  bool have_reference_ = false;
  std::uint64_t reference_rx_ns_ = 0;
  std::uint32_t reference_seq_ = 0;
  std::uint64_t reference_stamp_ns_ = 0;
  std::uint64_t reference_valid_until_ns_ = 0;
  std::uint64_t engage_grace_until_ns_ = 0;
  Eigen::Vector3d reference_B_m_s_ = Eigen::Vector3d::Zero();
  bool have_command_ = false;
  std::uint32_t command_seq_ = 0;
  std::uint64_t command_stamp_ns_ = 0;
  std::uint32_t last_accepted_command_seq_ = 0;
  bool any_command_accepted_ = false;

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
