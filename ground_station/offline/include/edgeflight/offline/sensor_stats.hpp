#pragma once
// Camera figures of a recorded take that the simulator's sensor model needs (`efctl sensor-stats`).
//
// SensorStatsAccumulator is fed the frames of a take in file order and computes, without any
// dataset or clock dependency (so tests feed it synthetic frames):
//   - temporal noise [DN std] on static stretches: for consecutive static frames the difference
//     of the pixels that are flat in the previous frame (residual sub-pixel motion on edges is
//     not noise), minus its median (removes a global gain step), 3-sigma clipped (robust to the
//     few pixels that still move), corrected for the clipping, divided by sqrt(2);
//   - per-frame mean intensity: std of its relative frame-to-frame change (all frames and
//     static frames), and the strongest spectral line of the high-passed relative mean
//     (flicker) with its amplitude and the spectrum's median amplitude (the noise floor);
//   - vignetting: the take's mean image fitted as a (1 - v rho^2), rho^2 = squared image radius
//     over the corner's (the simulator's model), plus the corner-to-centre brightness ratio;
//   - stamps: jitter = std of (interval - median) over intervals in [0.5, 1.5] median; dropped =
//     the frames missing in intervals > 1.5 median (round(interval / median) - 1 each, so a gap
//     of several periods counts every frame it lost), as a rate per frame slot (intervals +
//     dropped: the simulator's frame_drop_rate); repeated = frames whose mean |difference| to the previous frame is
//     at most near_repeat_mean_abs_dn (byte-identical ones included); each as a rate per interval;
//   - capture jitter (the stamp's error about the true exposure instant, which the stamps
//     alone cannot show: a logger stamps on arrival): the image shift of every textured pair
//     (2-D SAD over +-shift_search_px, parabolic sub-pixel) against the shift its interval
//     should have at the local image velocity (the 2*capture_half_window neighbouring intervals'
//     shifts over their stamped time, the pair itself left out). The residual time
//     shift/velocity - interval is e_k+1 - e_k for per-stamp errors e; its std (residuals
//     beyond one median interval are matching failures and left out) over sqrt(2) is the
//     per-stamp error, also given as a fraction of the median interval;
//   - partly stale frames: a frame (not a whole repeat) with at least stale_min_rows rows of the
//     left image byte for byte those of the previous frame (a band sent again from the previous
//     capture; real sensor noise never repeats a row), with their mean number of such rows;
//   - row-timing split: for a moving textured pair (image shift >= capture_min_shift_px, neither
//     frame partly stale), the shifts of the top and the bottom half of the image apart; their
//     difference along the pair's shift, over its length, is the part of the interval by which
//     the two halves' capture instants moved apart. Only for a translation parallel to the
//     ground is it 0 for frames taken at one instant: a yaw, a tilt or a height change moves the
//     halves apart too, so a real take is compared with its rendered trajectory (efctl eval
//     --simulate --keep-rendered). Robust std (1.4826 MAD) and the fraction of pairs beyond
//     row_split_beyond_intervals;
//   - sharpness change (blur that differs from frame to frame, e.g. the board shaking during the
//     exposure): per frame and image axis the mean |forward difference| over both cameras'
//     interiors (sharpness_border_px left out: vignetting and edge effects); the std of
//     ln(energy_k / energy_k-1) over consecutive usable, textured, non-repeated pairs, per axis;
//   - texture: per frame the mean |horizontal central difference| (the edge-histogram energy
//     EdgeFlow matches on); a frame is textureless below texture_threshold_dn, and so is an image
//     column whose mean falls below it.
#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/edgeflow/config.hpp"

namespace edgeflight::offline {

struct SensorStatsOptions {
  // A frame is static when the OptiTrack speed and angular rate at its stamp are below these
  // and it lies in a run of at least static_min_frames such frames.
  double static_speed_m_s = 0.05;
  double static_rate_rad_s = 0.1;
  int static_min_frames = 3;
  double truth_half_window_s = 0.15;  // central-difference window of the truth rates
  double near_repeat_mean_abs_dn = 0.2;
  // Noise pixels: |I(x+1) - I(x-1)| + |I(y+1) - I(y-1)| of the previous frame at most this.
  int flat_gradient_dn = 6;
  double texture_threshold_dn = 2.0;
  double flicker_min_hz = 0.5;
  int shift_search_px = 10;
  int capture_half_window = 3;
  double capture_min_shift_px = 3.0;  // local image motion per median interval for a residual
  int sharpness_border_px = 8;
  int stale_min_rows = 4;
  double row_split_beyond_intervals = 0.25;
  double flicker_line_over_floor = 4.0;  // a line counts as flicker when this far above the median
  // The board's fields of view (EdgeFlow's): vignetting's rho is measured in the renderer's
  // normalisation, pinhole offsets (u - cx) / fx, (v - cy) / fy over the corner's.
  double fov_x_rad = edgeflow::Config{}.fov_x_rad;
  double fov_y_rad = edgeflow::Config{}.fov_y_rad;
};

struct SensorStats {
  int frames = 0;
  int intervals = 0;
  int static_frames = 0;
  int noise_pairs = 0;
  double noise_std_dn = 0.0;          // NaN without static pairs
  double mean_dn = 0.0;
  double mean_rel_change_std = 0.0;   // all consecutive frame pairs
  double static_mean_rel_change_std = 0.0;  // static pairs only (gain/exposure alone); NaN without
  double flicker_hz = 0.0;            // strongest line; significant says whether it is flicker
  double flicker_amplitude_rel = 0.0;
  double flicker_floor_rel = 0.0;
  bool flicker_significant = false;
  double vignetting = 0.0;            // fitted v of gain (1 - v rho^2)
  double corner_to_centre = 0.0;      // mean of the four 8x8 corner blocks over the 16x16 centre
  double median_interval_s = 0.0;
  double jitter_std_s = 0.0;
  int capture_residuals = 0;
  double capture_jitter_std_s = 0.0;           // NaN without enough moving, textured stretches
  double capture_jitter_period_fraction = 0.0; // the same over the median interval
  int dropped = 0;
  int repeated = 0;
  int bursts = 0;                     // 0 < interval < 0.5 median
  double dropped_rate = 0.0;          // per frame slot (intervals + dropped)
  double repeated_rate = 0.0;
  int partly_stale = 0;              // frames with a stale band of rows (see above)
  double partly_stale_rate = 0.0;     // per interval
  double stale_rows_mean = 0.0;       // rows per partly stale frame; NaN without any
  int row_timing_pairs = 0;
  double row_timing_split_std_intervals = 0.0;    // robust std [intervals]; NaN without pairs
  double row_timing_split_beyond_fraction = 0.0;  // of the pairs, |split| > row_split_beyond_intervals
  int sharpness_pairs = 0;
  double sharpness_change_x = 0.0;    // std of ln(edge energy ratio) of consecutive frames; NaN without pairs
  double sharpness_change_y = 0.0;
  double textureless_frame_fraction = 0.0;
  double textureless_column_fraction = 0.0;
  double median_texture_dn = 0.0;
};

// Frames of one camera pair (left and right, each width x height, row-major). `right` may be null
// (mono). `static_frame`: the truth says the camera was at rest. `usable`: a frame the flow tools
// would feed (no stamp fault); unusable frames still count in the stamp figures.
class SensorStatsAccumulator {
 public:
  SensorStatsAccumulator(int width, int height, SensorStatsOptions options = {});
  void add(double t_s, const std::uint8_t* left, const std::uint8_t* right, bool static_frame, bool usable = true);
  // A listed frame whose image cannot be read: its stamp still counts for the intervals (it was
  // not dropped by the camera), nothing else.
  void add_stamp_only(double t_s) { interval_stamps_.push_back(t_s); }
  SensorStats finish() const;

 private:
  void add_noise_pair(const std::uint8_t* cur, const std::uint8_t* prev);
  void capture_jitter(SensorStats& s) const;

  int width_, height_;
  std::size_t n_;
  SensorStatsOptions opt_;
  std::vector<double> stamps_;           // frames added with pixels
  std::vector<double> interval_stamps_;  // every listed frame, unreadable ones too
  std::vector<double> means_;
  std::vector<std::uint8_t> usable_;
  std::vector<std::uint8_t> static_;
  std::vector<std::uint8_t> repeated_;
  std::vector<int> stale_rows_;  // left-image rows equal to the previous frame's (0 for a whole repeat)
  std::vector<double> texture_;
  std::vector<double> energy_x_, energy_y_;  // mean |forward difference| per axis (interior)
  std::vector<double> shift_x_, shift_y_;  // image shift from the previous frame [px] (NaN: none)
  std::vector<double> row_split_;          // row-timing split of that pair (NaN: none)
  std::vector<double> column_energy_;  // per frame and column (both cameras side by side)
  std::vector<double> sum_image_;      // per camera pixel, left then right
  int sum_images_ = 0;
  bool stereo_ = false;
  std::vector<std::uint8_t> prev_;     // previous frame, left then right
  bool have_prev_ = false;
  double noise_sum_sq_ = 0.0;
  double noise_count_ = 0.0;
  int noise_pairs_ = 0;
  std::vector<int> diff_;
};

// Marks the frames at rest: speed and angular rate from the truth (NaN = unknown = not static),
// then runs shorter than min_frames are cleared.
std::vector<std::uint8_t> static_frames(const std::vector<double>& speed_m_s, const std::vector<double>& rate_rad_s,
                                        const SensorStatsOptions& options);

}  // namespace edgeflight::offline
