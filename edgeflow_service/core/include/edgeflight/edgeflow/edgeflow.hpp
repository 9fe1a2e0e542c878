// EdgeFlow: optical flow, divergence and stereo height from edge-feature histograms
// (McGuire et al., ICRA 2016, Section II), as an allocation-free, clock-free core.
//
// Conventions (see /work/shared/DESIGN.md):
//  - image x to the right (columns), y down (rows);
//  - flow +x = image CONTENT moved toward +x between the compared frames;
//  - all flows in the result are per frame (accumulated displacement / horizon n) and include
//    rotation: the caller removes rotation, the core only uses it to centre its search.
//
// Inputs of EdgeFlow::update:  left image (flow + stereo), optional right image (stereo only),
//                              rotation pixel shift since the previous frame, frame stamp [s].
// Output:                      FlowResult (validity flags + status; never throws per frame).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "edgeflight/config/param.hpp"

namespace edgeflight::edgeflow {

// Fixed bounds of the core's buffers (histogram.hpp, matching.hpp, stereo.hpp); here because the
// configuration's declared ranges need them.
inline constexpr int kMaxImageWidth = 640;
inline constexpr int kMaxImageHeight = 480;
inline constexpr int kMaxSearch = 32;
inline constexpr int kMaxHalfWindow = 64;
inline constexpr int kMaxDisparityRange = 128;  // d_max - d_min + 1

// Non-owning 8-bit grayscale image, row-major; stride in bytes (>= width).
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;
};

// Pixel shift (content motion convention, +x = content toward +x).
struct Shift {
  float x_px = 0.f;
  float y_px = 0.f;
};

enum class GradientKind : std::uint8_t {
  kCentralDifference,  // |I(x+1) - I(x-1)| (the reference definition)
  kSobel,              // |3x3 Sobel| (the paper's filter)
};

enum class SubpixelMethod : std::uint8_t {
  kParabola,     // parabola through the SAD minimum and its two neighbours (default)
  kEquiangular,  // symmetric V ("equiangular line") fit; unbiased for V-shaped SAD costs
};

// Histogram sample type for computation. int32 because Sobel column sums exceed uint16
// (96 rows * 1020 = 97920) and 640x480 central-difference sums exceed it (480 * 255 = 122400).
// The ring stores uint16 (sum >> s, s chosen so the largest possible sum fits: s = 0 for 128x96
// central difference, 1 for 128x96 Sobel), which halves the state.
using HistValue = std::int32_t;

struct Config {
  // Buffers are sized from these in the constructor; larger frames are rejected.
  int max_width = 128;
  int max_height = 96;

  int half_window = 9;  // W: SAD window is 2W+1 bins (the paper's 18-pixel window)
  int search = 10;      // D: displacements -D..D around the search centre
  bool subpixel = true;
  SubpixelMethod subpixel_method = SubpixelMethod::kParabola;
  GradientKind gradient = GradientKind::kCentralDifference;
  // Gauss-Newton refinement of the fitted line on the histograms (refine.hpp); removes the
  // pixel-locking bias of SAD interpolation. 0 iterations = the paper's method as is. Stereo uses
  // one step (enough there, measured).
  int refine_iterations = 2;

  // Adaptive time horizon (ring of the last horizon_max histograms).
  int horizon_max = 10;  // N
  bool adaptive_horizon = true;  // false: always compare with the previous frame
  // Cross-axis limit: the x histogram sums rows, so motion along y replaces rows and decorrelates
  // it. Axis a's horizon n is limited so that the OTHER axis's accumulated shift |p_b|*n stays
  // within cross_axis_fraction * (extent of the image along b). See README / horizon.hpp.
  float cross_axis_fraction = 0.05f;
  // Cross-axis compensation (n = 1 only): when the other axis moved by S >= cross_compensation_min_px
  // since the previous frame, the rows (columns) that entered / left the view are subtracted from
  // both histograms using edge strips up to cross_compensation_px deep. 0 disables. This is the
  // fallback when band compensation (below) has no band; strips are not computed where the
  // other axis moves >= 1.25 * band_compensation_min_px (bands cover that). 6 keeps the state
  // within 16 KiB next to the band ring (each strip level costs 896 B at 128x96).
  int cross_compensation_px = 6;
  float cross_compensation_min_px = 0.5f;
  // Long-horizon cross-axis compensation (n >= 2): while the other axis moves at least
  // band_compensation_min_px per frame and this axis is slower than 1 px/frame, every frame keeps
  // the part of its histogram summed over the band of rows (columns) that will leave the view
  // (up to band_compensation_fraction of the other axis's extent). A later frame is compared
  // with it over the common scene part only, so the horizon need not obey the cross-axis limit.
  // 0 disables (then the cross-axis limit applies as described above).
  float band_compensation_fraction = 0.25f;
  float band_compensation_min_px = 1.5f;

  // Camera / stereo.
  double baseline_m = 0.06;
  double fov_x_rad = 57.4 * 3.14159265358979323846 / 180.0;
  double fov_y_rad = 44.5 * 3.14159265358979323846 / 180.0;
  bool stereo = true;
  int disparity_min_px = -8;  // raw (uncorrected) disparity search range, left x - right x
  int disparity_max_px = 40;
  double disparity_offset_px = 0.0;   // subtracted from the raw disparity (unrectified boards)
  double min_disparity_px = 0.25;     // corrected disparity below this -> height invalid

  // Quality scales (see quality.hpp for the formula).
  float texture_ref = 4.0f;       // mean |gradient| per pixel [gray levels] counted as full texture
  float residual_ref_px = 0.5f;   // line-fit RMS residual [px over the horizon] that halves quality

  // Throws config::ConfigError naming the key, the bad value and the allowed range.
  void validate() const;
  bool operator==(const Config&) const = default;

  template <class V>
  void visit(V& v) {
    constexpr double kPi = 3.14159265358979323846;
    v("max_width", max_width, {.unit = "px", .min = 3, .max = kMaxImageWidth, .doc = "buffers sized for frames up to this width; larger frames are rejected"});
    v("max_height", max_height, {.unit = "px", .min = 3, .max = kMaxImageHeight, .doc = "buffers sized for frames up to this height"});
    v("half_window", half_window, {.unit = "bins", .min = 1, .max = kMaxHalfWindow, .doc = "W: SAD window is 2W+1 bins"});
    v("search", search, {.unit = "px", .min = 1, .max = kMaxSearch, .doc = "D: displacements -D..D around the search centre"});
    const int need_px = 2 * (half_window + search) + 2;
    v.check("max_width", max_width, max_width >= need_px, "at least 2 ($half_window + $search) + 2");
    v.check("max_height", max_height, max_height >= need_px, "at least 2 ($half_window + $search) + 2");
    v("subpixel", subpixel, {.doc = "sub-pixel interpolation of the SAD minimum"});
    v.choice("subpixel_method", subpixel_method,
             {{"parabola", SubpixelMethod::kParabola}, {"equiangular", SubpixelMethod::kEquiangular}},
             {.doc = "interpolation through the SAD minimum"});
    v.choice("gradient", gradient, {{"central_difference", GradientKind::kCentralDifference}, {"sobel", GradientKind::kSobel}},
             {.doc = "edge filter"});
    v("refine_iterations", refine_iterations, {.min = 0, .max = 10, .doc = "Gauss-Newton refinement steps of the fitted line (0: the paper's method)"});
    v("horizon_max", horizon_max, {.unit = "frames", .min = 1, .max = 64, .doc = "N: longest time horizon"});
    v("adaptive_horizon", adaptive_horizon, {.doc = "false: always compare with the previous frame"});
    v("cross_axis_fraction", cross_axis_fraction, {.min = 0, .max = 1, .min_open = true, .max_open = true, .doc = "cross-axis limit on the horizon, fraction of the other axis's extent"});
    v("cross_compensation_px", cross_compensation_px, {.unit = "px", .min = 0, .max = kMaxSearch, .doc = "edge strips subtracted for cross-axis motion (n = 1); 0 disables"});
    v.check("cross_compensation_px", cross_compensation_px, cross_compensation_px <= (max_width < max_height ? max_width : max_height) / 4,
            "at most min($max_width, $max_height) / 4");
    v("cross_compensation_min_px", cross_compensation_min_px, {.unit = "px", .min = 0, .max = 1000, .min_open = true, .max_open = true, .doc = "other-axis motion from which strips are subtracted"});
    v("band_compensation_fraction", band_compensation_fraction, {.min = 0, .max = 0.5, .max_open = true, .doc = "long-horizon band compensation, fraction of the other axis's extent; 0 disables"});
    v("band_compensation_min_px", band_compensation_min_px, {.unit = "px/frame", .min = 0, .max = 1000, .min_open = true, .max_open = true, .doc = "other-axis speed from which bands are kept"});
    v("baseline_m", baseline_m, {.unit = "m", .min = 0, .max = 10, .min_open = true, .max_open = true, .doc = "stereo baseline"});
    v("fov_x_rad", fov_x_rad, {.unit = "rad", .min = 0, .max = kPi, .min_open = true, .max_open = true, .doc = "field of view along image x"});
    v("fov_y_rad", fov_y_rad, {.unit = "rad", .min = 0, .max = kPi, .min_open = true, .max_open = true, .doc = "field of view along image y"});
    v("stereo", stereo, {.doc = "stereo height from the right image"});
    v("disparity_min_px", disparity_min_px, {.unit = "px", .min = -kMaxImageWidth / 2, .max = kMaxImageWidth / 2, .doc = "raw disparity search range (left x - right x), lower end"});
    v("disparity_max_px", disparity_max_px, {.unit = "px", .min = -kMaxImageWidth / 2, .max = kMaxImageWidth / 2, .doc = "raw disparity search range, upper end"});
    v.check("disparity_min_px", disparity_min_px, 2 * disparity_min_px >= -max_width && 2 * disparity_min_px <= max_width,
            "within +-$max_width / 2");
    v.check("disparity_max_px", disparity_max_px,
            disparity_max_px >= disparity_min_px + 2 && disparity_max_px <= disparity_min_px + kMaxDisparityRange - 1 &&
                2 * disparity_max_px <= max_width,
            "in [$disparity_min_px + 2, $disparity_min_px + 127] and at most $max_width / 2");
    // The fixed set of compared left bins must keep at least a third of the image.
    const int bins = (max_width - 2 + (disparity_min_px < 0 ? disparity_min_px : 0)) - (1 + (disparity_max_px > 0 ? disparity_max_px : 0)) + 1;
    v.check("disparity_max_px", disparity_max_px, !stereo || bins >= max_width / 3,
            "a range $disparity_min_px..$disparity_max_px leaving at least $max_width / 3 compared bins");
    v("disparity_offset_px", disparity_offset_px, {.unit = "px", .min = -kMaxImageWidth / 2.0, .max = kMaxImageWidth / 2.0, .min_open = true, .max_open = true, .doc = "subtracted from the raw disparity (unrectified boards)"});
    v.check("disparity_offset_px", disparity_offset_px, 2.0 * disparity_offset_px > -max_width && 2.0 * disparity_offset_px < max_width,
            "within +-$max_width / 2 (exclusive)");
    v("min_disparity_px", min_disparity_px, {.unit = "px", .min = 0, .max = kMaxImageWidth / 2.0, .min_open = true, .max_open = true, .doc = "corrected disparity below this: height invalid"});
    v.check("min_disparity_px", min_disparity_px, 2.0 * min_disparity_px < max_width, "below $max_width / 2");
    v("texture_ref", texture_ref, {.unit = "gray levels", .min = 0, .max = 1020, .min_open = true, .max_open = true, .doc = "mean |gradient| per pixel counted as full texture"});
    v("residual_ref_px", residual_ref_px, {.unit = "px", .min = 0, .max = 100, .min_open = true, .max_open = true, .doc = "line-fit RMS residual that halves quality"});
  }
};

enum class Status : std::uint8_t {
  kOk,
  kFirstFrame,   // histograms stored, nothing to compare with yet
  kNullImage,    // left.data == nullptr (or right given with null data)
  kBadSize,      // zero / too small / larger than the configured max / stride < width / L-R mismatch
  kSizeChanged,  // size differs from the previous frame: state reset, frame stored as first
  kBadStamp,     // t_s non-finite or not increasing: frame ignored, state kept
  kNoFlow,       // frame processed but neither axis produced a fit (e.g. no texture)
};
const char* to_string(Status s);

struct FlowResult {
  bool valid = false;  // both axes produced a flow (per-axis flags below)
  Status status = Status::kFirstFrame;

  float flow_x_px = 0.f;  // per frame, at the image centre, incl. rotation
  float flow_y_px = 0.f;
  float div_x = 0.f;      // slope of the displacement along x [1/frame]
  float div_y = 0.f;
  bool flow_x_valid = false;
  bool flow_y_valid = false;
  float quality_x = 0.f;  // [0, 1]
  float quality_y = 0.f;
  int horizon_x = 0;      // frames between the compared histograms
  int horizon_y = 0;
  float search_offset_x_px = 0.f;  // search centre used (sum of rotation shifts over the horizon)
  float search_offset_y_px = 0.f;
  int valid_positions_x = 0;
  int valid_positions_y = 0;

  // Per-frame interval over the horizon used: (t - t_{-n}) / n. dt_x_s / dt_y_s per axis; dt_s
  // is the one over the longer of the two horizons (equal to both when horizons agree).
  double dt_s = 0.0;
  double dt_x_s = 0.0;
  double dt_y_s = 0.0;

  // Stereo. Invalid -> height_valid = false, height_m = NaN (core only: nodes never publish NaN).
  float height_m = std::numeric_limits<float>::quiet_NaN();
  bool height_valid = false;
  float disparity_px = std::numeric_limits<float>::quiet_NaN();      // after offset
  float raw_disparity_px = std::numeric_limits<float>::quiet_NaN();  // before offset
  float quality_stereo = 0.f;
};

class EdgeFlow {
 public:
  // Validates (throws std::invalid_argument) and preallocates every buffer.
  explicit EdgeFlow(const Config& config);

  // Forget all history (next frame is a first frame). No allocation.
  void reset();

  // rotation_shift_px: pixel shift that body rotation caused since the PREVIOUS frame (caller
  // integrates gyro between the two frame stamps). The core sums it over the horizon it chooses
  // and centres its search there; the returned flow still includes rotation.
  // right.data == nullptr -> no stereo for this frame (height_valid = false).
  // Never allocates, never throws.
  FlowResult update(const ImageView& left, const ImageView& right, const Shift& rotation_shift_px,
                    double t_s);

  const Config& config() const { return config_; }
  // Focal length [px] along x for the current (or max) width: (w/2) / tan(fov_x/2).
  double focal_x_px(int width_px) const;

  // Bytes of per-frame state kept across frames (histogram ring, stamps, rotation ring, the
  // previous frame's edge strips, previous flows). Buffers only used inside one update (incl. the
  // current frame's strip set) are in scratch_bytes().
  std::size_t state_bytes() const;
  std::size_t scratch_bytes() const;

 private:
  struct AxisResult;
  struct Strips;
  // band: other_shift_px is the other axis's total shift over the n frames and the comparison
  // uses the band kept with the earlier frame (long-horizon compensation).
  AxisResult match_axis(bool x_axis, int n, float other_shift_px, bool band = false,
                        const ImageView* img = nullptr);
  int band_horizon(bool x_axis, float other_now_px, float& total_shift_px) const;
  void store_band(const ImageView& img, bool x_axis);
  int horizon_for(bool x_axis, int available) const;  // from the latest flows (prev_*)
  int strip_depth_for(bool valid, float flow_px) const;
  int slot_back(int k) const { return (head_ - k + ring_capacity_) % ring_capacity_; }
  std::uint16_t* ring_hist(bool x_axis, int slot);
  std::uint16_t* strip(int set, int side, int k);  // side: 0 top, 1 bottom, 2 left, 3 right; k >= 1
  void compute_strips(const ImageView& img, int set, int rows_depth, int cols_depth);

  Config config_;
  int ring_capacity_ = 0;  // horizon_max + 1 histograms (current + N back)
  int max_len_x_ = 0;
  int max_len_y_ = 0;
  int hist_shift_ = 0;     // stored histogram = full sum >> hist_shift_ (fits uint16; 0 at 128x96 central)
  int strip_depth_ = 0;    // cross_compensation_px

  // Per-frame state kept across frames.
  std::vector<std::uint16_t> ring_x_;  // ring_capacity_ * max_width
  std::vector<std::uint16_t> ring_y_;  // ring_capacity_ * max_height
  std::vector<double> ring_t_s_;
  std::vector<Shift> ring_rot_;        // rotation shift that arrived WITH that frame (since its predecessor)
  // Two strip sets (previous frame / current frame, roles swap every frame); layout per set:
  // top, bottom: depth x max_width; left, right: depth x max_height.
  std::vector<std::uint16_t> strips_;
  int strip_rows_depth_[2] = {0, 0};   // rows computed in that set (0: none)
  int strip_cols_depth_[2] = {0, 0};
  int strip_cur_ = 0;
  int frames_ = 0;                     // frames stored since reset, saturating at ring_capacity_
  int head_ = 0;
  int width_ = 0;
  int height_ = 0;
  float prev_flow_x_ = 0.f;
  float prev_flow_y_ = 0.f;
  bool prev_valid_x_ = false;
  bool prev_valid_y_ = false;

  // Long-horizon compensation, per ring slot: that frame's band histogram (rows for hist_x,
  // columns for hist_y, stored >> hist_shift_), the band's side (+1 last lines, -1 first, 0 none)
  // and depth, and the per-frame flow estimated with that frame (NaN if invalid).
  std::vector<std::uint16_t> band_x_;
  std::vector<std::uint16_t> band_y_;
  std::vector<std::int8_t> band_side_;   // [slot * 2 + axis]
  std::vector<std::uint8_t> band_depth_;
  std::vector<Shift> ring_flow_;

  // Scratch used within one update (sized once in the constructor).
  std::vector<HistValue> cur_x_;       // full-precision histograms of the new frame
  std::vector<HistValue> cur_y_;
  std::vector<HistValue> right_x_;
  std::vector<HistValue> prev_buf_;    // compared histograms (widened, compensated)
  std::vector<HistValue> cur_buf_;
  std::vector<float> disp_;
  std::vector<std::uint8_t> valid_;
  std::vector<float> contrast_;
  std::vector<HistValue> band_tmp_;
  std::vector<HistValue> band_tmp2_;
};

}  // namespace edgeflight::edgeflow
