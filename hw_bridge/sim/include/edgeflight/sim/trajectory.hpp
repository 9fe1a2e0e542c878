#pragma once
// Pose-driven mode: the simulated stereo camera flown along a recorded trajectory (a take's
// OptiTrack poses) instead of the vehicle model, rendered at the take's own frame stamps. It is
// the realism check's simulator: the same motion and timing as the real take, only the sensor
// is simulated.
//
// Frames: OptiTrack (X, Y up, Z) -> W = (X, Z, -Y) (a proper rotation; height = Y), and the
// tracked body's axes (X_b, Y_b up, Z_b) -> B = (X_b, Z_b, -Y_b) the same way, so the logged
// roll (about X_b) and pitch (about Z_b) are B's roll and pitch, and the logged yaw, a
// right-handed turn about Y up, is a turn about -z_W: yaw_B = yaw_sign * yaw with yaw_sign = -1.
// `efctl eval` measures the same from the real takes (its heading frame R(s * yaw) fits best
// with s = +1 on takes 1, 3 and 4, which is this yaw_sign = -1). The camera sits on B through
// camera.mount_rpy_rad / p_BC_m as in the simulator; its heading on the board differs between
// recording sessions (efctl eval --simulate sets it from the take's fitted image-axis mapping).
//
// Clock: a record time t_rec [s] (the take's logger clock) is simulator time
// start_time_ns + round((t_rec - t0_rec) * 1e9), t0_rec = the first frame stamp. Stepping is on
// the physics grid (1 / sim.physics_rate_hz) as in Simulator:
//   - IMU at imu.rate_hz, where the trajectory has a valid state: gyro = the body rates of the
//     attitude (Euler rates by central difference, ZYX formula: the dataset's derived gyro, as
//     OptiTrackTrack::body_rates_at, with the yaw convention above), accel from the
//     specific force with a_W the second difference of position, both through ImuModel (its
//     noise and bias); a ground truth with each;
//   - frame k (logged stamp t_k) delivered at the first step at or after t_k + exposure/2
//     (stamps that do not increase are delivered right after their predecessor, in file order),
//     stamped t_k and rendered from the poses at the motion_blur_samples sub-exposure instants
//     of [x_k - E/2, x_k + E/2] around its exposure instant x_k = t_k - stamp_latency_s - e_k
//     (TrajectoryOptions), e_k the camera's stamp error (camera.stamp_jitter_period_fraction of the take's median
//     interval): a logged
//     stamp is the exposure instant plus the recording chain's delay and that error, so
//     rendering at the logged stamp itself would give the simulated frames an exact clock the
//     real ones never had. With probability camera.frame_repeat_rate a frame repeats the
//     previous one's pixels under its own stamp, as the real camera does; drops are not drawn
//     (a take's stamps are the frames that did arrive). Its ground truth (trigger kCamera) comes
//     just before it when the state at t_k is valid. Where the track has no pose (outside it, in
//     a tracking gap) a frame is rendered from the nearest logged pose (held), so every stamp of
//     the take gets a frame; no truth is given for it.
// Deterministic for (config, track, stamps); no allocation per step once constructed.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "edgeflight/dataset/optitrack.hpp"
#include "edgeflight/sim/simulator.hpp"

namespace edgeflight::sim {

struct TrajectoryOptions {
  // Central-difference half window of the velocity, acceleration (applied twice) and rates: the
  // dataset player's default (noise of a few 0.1 mm stays at the mm/s level over it).
  double derivative_half_window_s = 0.1;
  // Frames are rendered from the pose box-averaged over +-derivative_half_window_s (true) rather
  // than the logged pose (false). Why: the truth velocity, a central difference over that window,
  // is exactly the derivative of that average, so the rendered motion is the motion the camera is
  // scored against; the log's sample-to-sample noise (tenths of a degree in attitude, which at a
  // 7 Hz frame rate reads as ~0.1 m/s of flow) is marker jitter, not camera motion: the real
  // frames do not show it.
  bool smooth_pose = true;
  // The take's frame stamps lag their exposures by this [s] (its recording chain's delay, which
  // `efctl eval --simulate` measures on the real take): frame k is exposed around t_k - this.
  double stamp_latency_s = 0.0;
  int yaw_sign = -1;  // body yaw = yaw_sign * logged yaw (see above); 0: yaw held at 0
};

// OptiTrack -> W position, and logged (roll, pitch, yaw) -> ZYX angles of B in W (see above).
Eigen::Vector3d optitrack_to_W(const dataset::Vec3d& p_ot);
Eigen::Vector3d optitrack_to_rpy(const dataset::Vec3d& rpy_ot, int yaw_sign);

// A take folder's OptiTrack track (position.dat, cleaned) and its frame stamps in file order
// (flagged ones included): what TrajectorySimulator flies. False + one-line error for a bad
// folder or a missing / empty position.dat.
struct TakeTrajectory {
  dataset::OptiTrackTrack track;
  std::vector<double> frame_stamps_s;
  std::string optitrack_path;
};
bool load_take_trajectory(const std::string& dir, TakeTrajectory& out, std::string& error);

struct TrajectoryCounters {
  std::uint64_t steps = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_skipped = 0;      // IMU instants without a valid state (outside / gaps)
  std::uint64_t frames = 0;
  std::uint64_t frames_held = 0;      // rendered from a held pose (no valid pose at the stamp)
  std::uint64_t frames_repeated = 0;  // the previous frame's pixels again (camera.frame_repeat_rate)
  std::uint64_t budget_exhausted = 0;
};

class TrajectorySimulator {
 public:
  // Throws std::invalid_argument for an invalid config, an empty track or no frame stamp.
  TrajectorySimulator(const SimConfig& config, dataset::OptiTrackTrack track, std::vector<double> frame_stamps_s,
                      const TrajectoryOptions& options = {});
  TrajectorySimulator(const SimConfig& config, std::shared_ptr<const Texture> texture, dataset::OptiTrackTrack track,
                      std::vector<double> frame_stamps_s, const TrajectoryOptions& options = {});

  // As Simulator::step_until_ns: advance to the last step at or before t_ns.
  StepResult step_until_ns(std::uint64_t t_ns, SimulatorSink& sink,
                           std::uint64_t max_steps = std::numeric_limits<std::uint64_t>::max());
  // Runs to the end of the take (the last frame delivered).
  StepResult run_to_end(SimulatorSink& sink) { return step_until_ns(end_ns(), sink); }

  std::uint64_t time_ns() const { return time_ns_; }
  std::uint64_t end_ns() const { return end_ns_; }   // the step after which the last frame is delivered
  bool finished() const { return next_frame_ == stamps_ns_.size(); }
  std::size_t frame_count() const { return stamps_ns_.size(); }  // the take's frame stamps
  std::uint64_t to_sim_ns(double t_rec_s) const;     // record time -> simulator clock
  double to_record_s(std::uint64_t t_ns) const;
  const TrajectoryCounters& counters() const { return counters_; }
  const SimConfig& config() const { return config_; }
  const StereoRenderer& renderer() const { return renderer_; }
  const dataset::OptiTrackTrack& track() const { return track_; }

  // Pose of B at a record time: inside a valid stretch (true) the box average over
  // +-derivative_half_window_s when smooth_pose and the whole window is tracked, else the
  // interpolated pose; outside one the nearest logged pose (false).
  bool pose_at(double t_rec_s, BodyPose& pose) const;
  // Full state (position, velocity, acceleration, attitude, body rates) at a record time; false
  // when a difference would leave the valid stretch.
  bool state_at(double t_rec_s, VehicleState& state) const;

 private:
  bool smoothed_pose_at(double t_rec_s, BodyPose& pose) const;
  void emit_frame(std::size_t k, SimulatorSink& sink, StepResult& result);

  SimConfig config_;
  std::shared_ptr<const Texture> texture_;
  dataset::OptiTrackTrack track_;
  TrajectoryOptions options_;
  ImuModel imu_;
  StereoRenderer renderer_;
  FrameTiming timing_;
  double t0_rec_s_ = 0.0;
  std::vector<double> stamps_rec_s_;
  std::vector<std::uint64_t> stamps_ns_;
  std::vector<std::uint64_t> deliver_ns_;  // non-decreasing
  std::uint64_t dt_ns_ = 0;
  std::uint64_t imu_every_steps_ = 0;
  std::uint64_t step_index_ = 0;
  std::uint64_t time_ns_ = 0;
  std::uint64_t end_ns_ = 0;
  std::size_t next_frame_ = 0;
  std::vector<BodyPose> sub_poses_;
  std::vector<std::uint8_t> left_, right_;
  std::uint32_t imu_seq_ = 0, frame_seq_ = 0, truth_seq_ = 0;
  TrajectoryCounters counters_;
};

}  // namespace edgeflight::sim
