#pragma once
// The simulator facade: vehicle + wind + IMU + stereo camera on one fixed-step clock.
//
// Clock: integer nanoseconds, start_time_ns at the initial state, advancing by
// dt = 1e9 / physics_rate_hz per step. IMU samples are taken every physics/IMU-rate steps and
// frames are stamped every physics/camera-rate steps (first ones one period after start). A frame
// stamped t is exposed around x = t - e (e: its stamp error, camera.stamp_jitter_period_fraction;
// 0 = mid-exposure at t), rendered from the poses during [x - exposure/2, x + exposure/2]
// (interpolated between physics steps) and delivered once the simulator reaches both
// x + exposure/2 and t. Ground truth is delivered at every IMU sample and at every exposure
// instant (the camera trigger's, stamped x).
// Realism on the same clock: the attitude references reach the vehicle attitude_delay_s late;
// with baro.rate_hz > 0 the height loop acts on the baro/accelerometer estimate; rotor vibration
// (evaluated at each IMU instant and each sub-exposure instant) reaches the IMU and the camera
// pose but not the truth, which stays the rigid-body state.
//
// Wall-clock pacing is the caller's job: call step_until_ns(now) repeatedly; StepResult and
// time_ns() tell whether the target was reached within the step budget, so the caller can
// count and report falling behind instead of silently stretching time.
//
// Deterministic for (config, seed, sequence of set-points with their stamps). No allocation
// in steady state; not thread-safe (one owner thread).

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "edgeflight/sim/camera_effects.hpp"
#include "edgeflight/sim/baro.hpp"
#include "edgeflight/sim/config.hpp"
#include "edgeflight/sim/imu.hpp"
#include "edgeflight/sim/renderer.hpp"
#include "edgeflight/sim/texture.hpp"
#include "edgeflight/sim/types.hpp"
#include "edgeflight/sim/vehicle.hpp"
#include "edgeflight/sim/vibration.hpp"

namespace edgeflight::sim {

// Receives the simulator's outputs, in time order, from inside step_until*().
class SimulatorSink {
 public:
  virtual ~SimulatorSink() = default;
  virtual void on_imu(const ImuSample& /*sample*/) {}
  virtual void on_ground_truth(const GroundTruth& /*truth*/) {}
  virtual void on_frame(const StereoFrameView& /*frame*/) {}
};

struct StepResult {
  std::uint64_t steps = 0;         // physics steps taken by this call
  std::uint32_t imu_samples = 0;
  std::uint32_t frames = 0;
  std::uint32_t ground_truths = 0;
  bool reached_target = true;      // false when max_steps ran out first (the caller is behind)
};

struct SimulatorCounters {
  std::uint64_t steps = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t frames = 0;
  std::uint64_t setpoints_accepted = 0;
  std::uint64_t setpoints_rejected = 0;   // non-finite values or a stamp older than the held one
  std::uint64_t steps_hovering = 0;       // steps with no fresh set-point (none yet or stale)
  std::uint64_t steps_disarmed = 0;       // steps with the motors commanded off
  std::uint64_t touchdowns = 0;           // airborne -> on the floor transitions
  std::uint64_t budget_exhausted = 0;     // step_until calls that stopped at max_steps
  std::uint64_t frames_dropped = 0;       // camera.frame_drop_rate: not delivered (not in `frames`)
  std::uint64_t frames_repeated = 0;      // camera.frame_repeat_rate: previous pixels again (in `frames`)
};

// Ground truth of a vehicle state (seq / trigger unset); height is the camera's (at p_BC_m).
GroundTruth ground_truth_from_state(const VehicleState& state, const CameraConfig& camera, std::uint64_t stamp_ns);

class Simulator {
 public:
  // Validates `config` (std::invalid_argument), builds or loads the texture and preallocates.
  explicit Simulator(const SimConfig& config);
  // Same, with a texture supplied by the caller (shared, read-only); config.texture is ignored.
  Simulator(const SimConfig& config, std::shared_ptr<const Texture> texture);

  // Latest attitude set-point; stamp_ns on the simulator clock. Returns false and counts it
  // as rejected when a value is not finite or its stamp is older than the held set-point's.
  // It drives the vehicle while |time - stamp| <= setpoint_timeout_s; otherwise the vehicle
  // hovers level at the last accepted height reference if that set-point was armed (motors
  // stay off if it was not). Before any set-point: armed iff the vehicle started in the air.
  bool set_attitude_setpoint(const AttitudeSetpoint& setpoint);

  // Advance to the last physics step at or before t_ns (absolute simulator clock), delivering
  // outputs to `sink`, taking at most `max_steps` steps.
  StepResult step_until_ns(std::uint64_t t_ns, SimulatorSink& sink,
                           std::uint64_t max_steps = std::numeric_limits<std::uint64_t>::max());
  // Same with t_s in seconds since start_time_ns.
  StepResult step_until(double t_s, SimulatorSink& sink,
                        std::uint64_t max_steps = std::numeric_limits<std::uint64_t>::max());

  std::uint64_t time_ns() const { return time_ns_; }
  double time_s() const;                         // seconds since start_time_ns
  std::uint64_t step_ns() const { return dt_ns_; }
  const VehicleState& vehicle_state() const { return vehicle_.state(); }
  const Eigen::Vector3d& wind_W_m_s() const { return wind_.wind_W_m_s(); }
  const SimulatorCounters& counters() const { return counters_; }
  const SimConfig& config() const { return config_; }
  const StereoRenderer& renderer() const { return renderer_; }
  const Texture& texture() const { return *texture_; }
  GroundTruth ground_truth_now() const;          // truth of the current state (seq/trigger unset)
  // The autopilot's height estimate and the rotor state (the estimate is unused when baro.rate_hz = 0).
  const HeightEstimator& height_estimator() const { return height_estimator_; }
  const BaroModel& baro() const { return baro_; }
  const RotorPhase& rotor() const { return rotor_; }

 private:
  struct Snapshot {
    std::uint64_t stamp_ns = 0;
    VehicleState state;
    RotorPhase rotor;
  };
  struct AttitudeRefs {
    double roll_rad = 0.0;
    double pitch_rad = 0.0;
    double yaw_rate_rad_s = 0.0;
  };
  void step_once(SimulatorSink& sink, StepResult& result);
  void delay_attitude_refs(AttitudeSetpoint& active);
  // Interpolated from the snapshot ring; `rotor` (if given) gets the rotor phase at t_ns.
  VehicleState state_at(std::uint64_t t_ns, RotorPhase* rotor = nullptr) const;
  GroundTruth truth_from(const VehicleState& state, std::uint64_t stamp_ns) const;
  // Frame k is stamped on the camera's regular tick; its exposure (the stamp minus the stamp
  // error drawn for it) is rendered once that exposure has ended.
  void schedule_frame(std::uint64_t tick_step);
  void emit_frame(std::uint64_t stamp_ns, std::uint64_t exposure_ns, const FrameFate& fate, SimulatorSink& sink,
                  StepResult& result);
  void render_frame(std::uint64_t exposure_ns, double blur_time_s);  // into left_ / right_
  void deliver_frame(SimulatorSink& sink, StepResult& result);  // pending_frame_ (left_ / right_)

  SimConfig config_;
  std::shared_ptr<const Texture> texture_;
  Vehicle vehicle_;
  WindModel wind_;
  ImuModel imu_;
  StereoRenderer renderer_;
  FrameTiming frame_timing_;
  VibrationModel vibration_;
  BaroModel baro_;
  HeightEstimator height_estimator_;
  RotorPhase rotor_;
  std::vector<AttitudeRefs> attitude_delay_;  // ring, one slot per physics step of delay
  std::size_t attitude_delay_head_ = 0;
  std::uint64_t baro_every_steps_ = 0;     // 0: no baro, the height loop uses the true height

  std::uint64_t dt_ns_ = 0;
  std::uint64_t imu_every_steps_ = 0;
  std::uint64_t frame_every_steps_ = 0;
  std::uint64_t half_exposure_steps_ = 0;  // frames are delivered this many steps after their exposure
  std::uint64_t next_tick_step_ = 0;       // the next frame's stamp (camera tick), in steps
  std::uint64_t next_render_step_ = 0;     // the step at which its exposure has ended
  FrameFate next_fate_;
  std::uint64_t step_index_ = 0;
  std::uint64_t time_ns_ = 0;

  AttitudeSetpoint setpoint_;
  bool have_setpoint_ = false;
  double hover_height_m_ = 0.0;
  bool hover_armed_ = false;               // motors on while hovering without a fresh set-point

  std::vector<Snapshot> ring_;             // last physics states, for exposure interpolation
  std::vector<BodyPose> sub_poses_;
  std::vector<std::uint8_t> left_;
  std::vector<std::uint8_t> right_;
  std::uint32_t imu_seq_ = 0;
  std::uint32_t frame_seq_ = 0;
  std::uint32_t truth_seq_ = 0;
  // A frame whose stamp (exposure + stamp error) is later than its exposure's end waits until its
  // stamp: nothing can be delivered before the instant it is stamped with. The wait is below half
  // a frame period (the error's clamp), so the next frame never overtakes it.
  StereoFrameView pending_frame_;
  bool frame_pending_ = false;
  SimulatorCounters counters_;
};

}  // namespace edgeflight::sim
