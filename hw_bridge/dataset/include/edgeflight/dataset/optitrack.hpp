#pragma once
// OptiTrack ground truth of the stereo-board dataset (position.dat) and its cleaning.
//
// File: whitespace-separated rows `log_t_s ot_stamp X Y Z roll_deg pitch_deg yaw_deg`; Y is vertical
// (height), X and Z horizontal; yaw about the vertical axis. The log stamp shares the image clock.
//
// Cleaning (why): the logger polls the tracker faster than it delivers, so it writes the same pose
// again (in take1 nearly every other row), keeps writing the last pose while tracking is lost
// (frozen stretches of seconds), writes -431602080 while nothing is tracked, and repeats some log
// stamps. A real, tracked body never produces bit-identical consecutive poses (the tracker's noise
// is far above the printed precision), so:
//   - rows with the no-tracking value, non-finite or malformed rows are dropped (counted);
//   - rows with a log stamp <= the previous kept one are dropped (counted as repeated stamps);
//   - a row whose six pose values equal the previous row's is a repeat, dropped (counted); each
//     kept sample is the FIRST time a pose was logged, which is the best stamp for it;
//   - the track is split into valid stretches wherever two kept samples are more than
//     `max_gap_s` apart (tracking lost / frozen / no data); nothing is interpolated or
//     differentiated across a split, queries there return false ("invalid", never a made-up value).
#include <array>
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

#include "edgeflight/config/param.hpp"

namespace edgeflight::dataset {

struct OptiTrackConfig {
  double no_tracking_value = -431602080.0;
  double max_gap_s = 0.25;  // > ~5 missed tracker updates at 20-30 Hz: treat as tracking lost

  template <class V>
  void visit(V& v) {
    v("no_tracking_value", no_tracking_value, {.min = -1e300, .max = 1e300, .doc = "value the tracker logs while it has no pose"});
    v("max_gap_s", max_gap_s, {.unit = "s", .min = 0.0, .max = 10.0, .min_open = true, .doc = "longer gaps between samples: tracking lost"});
  }
  // Throws config::ConfigError naming the key, the value and the allowed range.
  void validate() const { config::validate(*this, "optitrack"); }
  bool operator==(const OptiTrackConfig&) const = default;
};

struct OptiTrackSample {
  double t_s = 0.0;  // log stamp (image clock)
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0;
  double yaw_rad = 0.0;  // unwrapped (continuous across +-pi) so it interpolates and differentiates
  int stretch = 0;       // index of the valid stretch this sample belongs to
};

struct OptiTrackStats {
  int rows = 0;
  int malformed_rows = 0;
  int no_tracking_rows = 0;
  int repeated_stamp_rows = 0;
  int repeated_pose_rows = 0;
  int gaps = 0;              // splits between valid stretches
  double gap_time_s = 0.0;   // total time inside those gaps
};

struct Vec3d {
  double x = 0.0, y = 0.0, z = 0.0;
};

class OptiTrackTrack {
 public:
  OptiTrackTrack() = default;
  // Cleans `rows` (each 8 values as in the file). Invalid config throws std::invalid_argument.
  OptiTrackTrack(const std::vector<std::array<double, 8>>& rows, int malformed_rows, const OptiTrackConfig& config);

  const std::vector<OptiTrackSample>& samples() const { return samples_; }
  const OptiTrackStats& stats() const { return stats_; }
  const OptiTrackConfig& config() const { return config_; }

  // Linear interpolation inside a valid stretch; false outside (before/after the track or in a gap).
  bool position_at(double t_s, Vec3d& p_m) const;
  // Roll, pitch, unwrapped yaw [rad], interpolated like the position.
  bool attitude_at(double t_s, Vec3d& rpy_rad) const;
  // Mean velocity over [t0, t1] = (p(t1) - p(t0)) / (t1 - t0); both ends in the SAME stretch.
  bool mean_velocity(double t0_s, double t1_s, Vec3d& v_m_s) const;
  // Central difference over +-half_window_s (a smoothing window: noise of a few 0.1 mm over 0.2 s
  // stays at the mm/s level while a 7 Hz frame interval is still resolved).
  bool velocity_at(double t_s, double half_window_s, Vec3d& v_m_s) const;
  // Euler-angle rates (d roll, d pitch, d yaw)/dt by central difference, like velocity_at.
  bool euler_rates_at(double t_s, double half_window_s, Vec3d& rates_rad_s) const;
  // Body rates w_B from the Euler rates assuming the ZYX (yaw-pitch-roll) convention with yaw about
  // the vertical: p = dphi - dpsi sin(theta), q = dtheta cos(phi) + dpsi sin(phi) cos(theta),
  // r = -dtheta sin(phi) + dpsi cos(phi) cos(theta). The dataset does not state the convention;
  // for the small tilts of these flights the difference between conventions is second order.
  bool body_rates_at(double t_s, double half_window_s, Vec3d& w_B_rad_s) const;

 private:
  // Index i with samples_[i].t <= t <= samples_[i+1].t in one stretch; returns false otherwise.
  bool bracket(double t_s, std::size_t& i, double& frac) const;
  bool interpolate(double t_s, Vec3d (*get)(const OptiTrackSample&), Vec3d& out) const;
  // (value(t1) - value(t0)) / (t1 - t0) with both ends in one stretch.
  bool difference(double t0, double t1, Vec3d (*get)(const OptiTrackSample&), Vec3d& rate) const;

  std::vector<OptiTrackSample> samples_;
  OptiTrackStats stats_;
  OptiTrackConfig config_;
};

// The dataset's derived gyro, as `hw_bridge dataset` publishes it and offline tools mirror it:
// body_rates_at(t, half_window_s) on the grid t_first + k / rate_hz (k counted, not summed) from
// the first to the last cleaned sample, where valid (tracking gaps leave holes).
struct DerivedRatesConfig {
  double rate_hz = 100.0;
  double half_window_s = 0.1;  // the central-difference half window (as the truth velocity's)
};
struct DerivedRate {
  double t_s = 0.0;  // take clock
  Vec3d w_B_rad_s;
};
std::vector<DerivedRate> derived_body_rates(const OptiTrackTrack& track, const DerivedRatesConfig& config = {});

// Parses and cleans. False + one-line error if the file is missing or has no valid row at all.
bool read_optitrack(const std::string& path, const OptiTrackConfig& config, OptiTrackTrack& out, std::string& error);
bool parse_optitrack(std::istream& in, const OptiTrackConfig& config, OptiTrackTrack& out, std::string& error);

// 2x2 orthogonal map (rotation, or rotation with reflection) from a horizontal reference frame to
// image axes: image = M * ref.
struct AxisMapping {
  double m[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
  double angle_rad = 0.0;  // rotation angle (of the rotation part; reflected: M = R(angle) * diag(1, -1))
  bool reflected = false;
  int samples = 0;
  double residual_rms = 0.0;  // RMS of |est - M ref| over the fit samples
  void apply(double a, double b, double& ix, double& iy) const {
    ix = m[0][0] * a + m[0][1] * b;
    iy = m[1][0] * a + m[1][1] * b;
  }
};

// Orthogonal Procrustes in 2-D, reflection allowed: M minimising sum |est_k - M ref_k|^2 over the
// pairs (closed form: best rotation angle atan2(C10 - C01, C00 + C11) and best reflection angle
// atan2(C10 + C01, C00 - C11) from C = sum est ref^T; the larger trace(M^T C) wins). Pairs with a
// non-finite value are skipped. Returns samples = 0 when nothing was usable.
AxisMapping fit_axis_mapping(const std::vector<std::array<double, 2>>& est, const std::vector<std::array<double, 2>>& ref);

}  // namespace edgeflight::dataset
