#include "edgeflight/dataset/optitrack.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace edgeflight::dataset {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

bool parse_row(const std::string& line, std::array<double, 8>& row, bool& blank) {
  std::istringstream ss(line);
  std::string tok;
  int n = 0;
  blank = true;
  while (ss >> tok) {
    blank = false;
    if (n >= 8) return false;
    double v = 0.0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size()) return false;
    row[static_cast<std::size_t>(n++)] = v;
  }
  return n == 8;
}

}  // namespace


OptiTrackTrack::OptiTrackTrack(const std::vector<std::array<double, 8>>& rows, int malformed_rows, const OptiTrackConfig& config)
    : config_(config) {
  config_.validate();
  stats_.rows = static_cast<int>(rows.size()) + malformed_rows;
  stats_.malformed_rows = malformed_rows;
  const std::array<double, 8>* prev_row = nullptr;
  int stretch = 0;
  double yaw_unwrap_offset = 0.0;
  double last_row_t = 0.0;
  for (const auto& r : rows) {
    bool finite = true;
    bool no_tracking = false;
    for (double v : r) finite = finite && std::isfinite(v);
    for (std::size_t k = 2; k < 8; ++k) no_tracking = no_tracking || r[k] == config_.no_tracking_value;
    if (!finite) {
      ++stats_.malformed_rows;
      continue;
    }
    if (no_tracking) {
      ++stats_.no_tracking_rows;
      continue;
    }
    // Compared with every logged row, not only kept samples: a pose repeat still used its stamp.
    if (prev_row != nullptr && !(r[0] > last_row_t)) {
      ++stats_.repeated_stamp_rows;
      continue;
    }
    last_row_t = r[0];
    if (prev_row != nullptr && std::equal(r.begin() + 2, r.end(), prev_row->begin() + 2)) {
      ++stats_.repeated_pose_rows;
      continue;
    }
    prev_row = &r;
    OptiTrackSample s;
    s.t_s = r[0];
    s.x_m = r[2];
    s.y_m = r[3];
    s.z_m = r[4];
    s.roll_rad = r[5] * kDegToRad;
    s.pitch_rad = r[6] * kDegToRad;
    double yaw = r[7] * kDegToRad + yaw_unwrap_offset;
    if (!samples_.empty()) {
      const double d = yaw - samples_.back().yaw_rad;
      if (d > kPi) yaw_unwrap_offset -= 2 * kPi;
      if (d < -kPi) yaw_unwrap_offset += 2 * kPi;
      yaw = r[7] * kDegToRad + yaw_unwrap_offset;
      const double gap = s.t_s - samples_.back().t_s;
      if (gap > config_.max_gap_s) {
        ++stretch;
        ++stats_.gaps;
        stats_.gap_time_s += gap;
      }
    }
    s.yaw_rad = yaw;
    s.stretch = stretch;
    samples_.push_back(s);
  }
}

bool OptiTrackTrack::bracket(double t_s, std::size_t& i, double& frac) const {
  if (samples_.empty() || !std::isfinite(t_s) || t_s < samples_.front().t_s || t_s > samples_.back().t_s) return false;
  const auto it = std::upper_bound(samples_.begin(), samples_.end(), t_s,
                                   [](double t, const OptiTrackSample& s) { return t < s.t_s; });
  // it points past the last sample with t_s <= query.
  std::size_t hi = static_cast<std::size_t>(it - samples_.begin());
  if (hi == samples_.size()) {  // query equals the last stamp
    i = samples_.size() - 1;
    frac = 0.0;
    return true;
  }
  i = hi - 1;
  if (samples_[i].stretch != samples_[hi].stretch) return false;
  frac = (t_s - samples_[i].t_s) / (samples_[hi].t_s - samples_[i].t_s);
  return true;
}

namespace {
Vec3d position_of(const OptiTrackSample& s) { return {s.x_m, s.y_m, s.z_m}; }
Vec3d attitude_of(const OptiTrackSample& s) { return {s.roll_rad, s.pitch_rad, s.yaw_rad}; }
}  // namespace

bool OptiTrackTrack::interpolate(double t_s, Vec3d (*get)(const OptiTrackSample&), Vec3d& out) const {
  std::size_t i = 0;
  double f = 0.0;
  if (!bracket(t_s, i, f)) return false;
  const Vec3d a = get(samples_[i]);
  const Vec3d b = f > 0.0 ? get(samples_[i + 1]) : a;
  out = {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.z + f * (b.z - a.z)};
  return true;
}

bool OptiTrackTrack::difference(double t0, double t1, Vec3d (*get)(const OptiTrackSample&), Vec3d& rate) const {
  if (!(t1 > t0)) return false;
  std::size_t i0 = 0, i1 = 0;
  double f0 = 0.0, f1 = 0.0;
  if (!bracket(t0, i0, f0) || !bracket(t1, i1, f1) || samples_[i0].stretch != samples_[i1].stretch) return false;
  Vec3d a, b;
  interpolate(t0, get, a);
  interpolate(t1, get, b);
  const double dt = t1 - t0;
  rate = {(b.x - a.x) / dt, (b.y - a.y) / dt, (b.z - a.z) / dt};
  return true;
}

bool OptiTrackTrack::position_at(double t_s, Vec3d& p) const { return interpolate(t_s, position_of, p); }

bool OptiTrackTrack::attitude_at(double t_s, Vec3d& rpy) const { return interpolate(t_s, attitude_of, rpy); }

bool OptiTrackTrack::mean_velocity(double t0, double t1, Vec3d& v) const { return difference(t0, t1, position_of, v); }

bool OptiTrackTrack::velocity_at(double t_s, double half_window_s, Vec3d& v) const {
  return half_window_s > 0.0 && difference(t_s - half_window_s, t_s + half_window_s, position_of, v);
}

bool OptiTrackTrack::euler_rates_at(double t_s, double half_window_s, Vec3d& rates) const {
  return half_window_s > 0.0 && difference(t_s - half_window_s, t_s + half_window_s, attitude_of, rates);
}

bool OptiTrackTrack::body_rates_at(double t_s, double half_window_s, Vec3d& w) const {
  Vec3d e, rpy;
  if (!euler_rates_at(t_s, half_window_s, e) || !attitude_at(t_s, rpy)) return false;
  const double sphi = std::sin(rpy.x), cphi = std::cos(rpy.x);
  const double sth = std::sin(rpy.y), cth = std::cos(rpy.y);
  w = {e.x - e.z * sth, e.y * cphi + e.z * sphi * cth, -e.y * sphi + e.z * cphi * cth};
  return true;
}

bool parse_optitrack(std::istream& in, const OptiTrackConfig& config, OptiTrackTrack& out, std::string& error) {
  std::vector<std::array<double, 8>> rows;
  int malformed = 0;
  std::string line;
  while (std::getline(in, line)) {
    std::array<double, 8> r{};
    bool blank = false;
    if (parse_row(line, r, blank)) {
      rows.push_back(r);
    } else if (!blank) {
      ++malformed;
    }
  }
  out = OptiTrackTrack(rows, malformed, config);
  if (out.samples().empty()) {
    error = "no valid OptiTrack row (" + std::to_string(out.stats().rows) + " rows, " +
            std::to_string(out.stats().no_tracking_rows) + " without tracking, " + std::to_string(out.stats().malformed_rows) +
            " malformed)";
    return false;
  }
  return true;
}

bool read_optitrack(const std::string& path, const OptiTrackConfig& config, OptiTrackTrack& out, std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = path + ": cannot open";
    return false;
  }
  if (!parse_optitrack(f, config, out, error)) {
    error = path + ": " + error;
    return false;
  }
  return true;
}

AxisMapping fit_axis_mapping(const std::vector<std::array<double, 2>>& est, const std::vector<std::array<double, 2>>& ref) {
  AxisMapping m;
  double c[2][2] = {{0, 0}, {0, 0}};
  const std::size_t n = std::min(est.size(), ref.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(est[k][0]) || !std::isfinite(est[k][1]) || !std::isfinite(ref[k][0]) || !std::isfinite(ref[k][1])) continue;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) c[i][j] += est[k][static_cast<std::size_t>(i)] * ref[k][static_cast<std::size_t>(j)];
    ++m.samples;
  }
  if (m.samples == 0) return m;
  const double rot_angle = std::atan2(c[1][0] - c[0][1], c[0][0] + c[1][1]);
  const double rot_score = std::hypot(c[1][0] - c[0][1], c[0][0] + c[1][1]);
  const double ref_angle = std::atan2(c[0][1] + c[1][0], c[0][0] - c[1][1]);
  const double ref_score = std::hypot(c[0][1] + c[1][0], c[0][0] - c[1][1]);
  m.reflected = ref_score > rot_score;
  m.angle_rad = m.reflected ? ref_angle : rot_angle;
  const double co = std::cos(m.angle_rad), si = std::sin(m.angle_rad);
  if (m.reflected) {
    m.m[0][0] = co; m.m[0][1] = si;
    m.m[1][0] = si; m.m[1][1] = -co;
  } else {
    m.m[0][0] = co; m.m[0][1] = -si;
    m.m[1][0] = si; m.m[1][1] = co;
  }
  double sq = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(est[k][0]) || !std::isfinite(est[k][1]) || !std::isfinite(ref[k][0]) || !std::isfinite(ref[k][1])) continue;
    double ix = 0, iy = 0;
    m.apply(ref[k][0], ref[k][1], ix, iy);
    sq += (est[k][0] - ix) * (est[k][0] - ix) + (est[k][1] - iy) * (est[k][1] - iy);
  }
  m.residual_rms = std::sqrt(sq / m.samples);
  return m;
}

std::vector<DerivedRate> derived_body_rates(const OptiTrackTrack& track, const DerivedRatesConfig& config) {
  std::vector<DerivedRate> out;
  const auto& s = track.samples();
  if (s.empty() || !(config.rate_hz > 0.0)) return out;
  const double step = 1.0 / config.rate_hz;
  for (std::size_t k = 0;; ++k) {
    const double t = s.front().t_s + static_cast<double>(k) * step;
    if (t > s.back().t_s) break;
    Vec3d w;
    if (track.body_rates_at(t, config.half_window_s, w)) out.push_back({t, w});
  }
  return out;
}

}  // namespace edgeflight::dataset
