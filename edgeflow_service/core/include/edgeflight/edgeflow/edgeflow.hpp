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

#include "edgeflight/edgeflow/compensation.hpp"
#include "edgeflight/edgeflow/config.hpp"
#include "edgeflight/edgeflow/types.hpp"

namespace edgeflight::edgeflow {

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

  // Stereo. height_m is the filtered height (height_filter.hpp; the raw one when the filter is
  // off): finite from the first measurement on, also while held; height_valid says whether it
  // is certain enough to use (the raw one: whether this frame matched). Before any measurement,
  // height_m = NaN (core only: nodes never publish NaN).
  float height_m = std::numeric_limits<float>::quiet_NaN();
  bool height_valid = false;
  float height_std_m = std::numeric_limits<float>::quiet_NaN();
  bool height_measured = false;  // this frame's stereo measurement went into height_m
  float raw_height_m = std::numeric_limits<float>::quiet_NaN();  // this frame's own B*f/d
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
  // Everything kept for one histogram axis (x: hist_x, one bin per column; y: hist_y, per row).
  struct AxisState {
    Axis axis = Axis::kX;
    int max_len = 0;                  // histogram capacity: max_width (x) / max_height (y)
    int length = 0;                   // current histogram length: width (x) / height (y)
    std::vector<std::uint16_t> ring;  // ring_capacity_ * max_len stored histograms (sum >> hist_shift_)
    std::vector<float> rot_px;        // per slot: rotation shift along this axis that arrived WITH that
                                      // frame (since its predecessor)
    std::vector<float> flow_px;       // per slot: per-frame flow measured with that frame (NaN: none)
    AxisMotion prev;                  // latest flow (the previous frame's until update() ends)
    BandCompensation band;            // long-horizon cross-axis compensation
    StripCompensation strips;         // horizon-1 cross-axis compensation
    std::vector<HistValue> cur;       // scratch: this frame's full-precision histogram
  };
  // One axis's measurement in this update.
  struct AxisResult {
    bool valid = false;
    float flow_px = 0.f;
    float div = 0.f;
    float quality = 0.f;
    int horizon = 0;
    float offset_px = 0.f;
    int positions = 0;
    double dt_s = 0.0;
  };

  void allocate_axis(AxisState& a, Axis axis, int max_len);
  AxisState& other(const AxisState& a) { return axes_[a.axis == Axis::kX ? 1 : 0]; }
  const AxisState& other(const AxisState& a) const { return axes_[a.axis == Axis::kX ? 1 : 0]; }
  RingIndex ring() const { return RingIndex{ring_capacity_, head_}; }
  int slot_back(int k) const { return ring().back(k); }
  std::uint16_t* ring_hist(AxisState& a, int slot) {
    return a.ring.data() + static_cast<std::size_t>(slot) * static_cast<std::size_t>(a.max_len);
  }

  // update() steps, in order.
  Status check_input(const ImageView& left, const ImageView& right, double t_s, bool have_right);
  void store_frame(const ImageView& left, const Shift& rotation_shift_px, double t_s);
  void prepare_strips(const ImageView& left, int n_x, int n_y);
  void measure_height(const ImageView& right, double t_s, FlowResult& r);
  AxisResult measure_axis(AxisState& a, int n_paper, float other_shift_px, const ImageView& left);
  void fill_flow(const AxisResult& x, const AxisResult& y, double t_s, FlowResult& r) const;
  void finish_frame(const ImageView& left, const AxisResult& x, const AxisResult& y);

  int horizon_for(const AxisState& a, int available) const;  // paper rule + cross-axis limit
  // One comparison of the current frame with the frame n back; band: over the common lines of the
  // band kept with that frame (other_shift_px = the other axis's total shift over the n frames),
  // else with strip compensation at n = 1 (other_shift_px = the other axis's latest shift).
  AxisResult match_axis(AxisState& a, int n, float other_shift_px, bool band, const ImageView& img);
  void compensate(AxisState& a, int n, float other_shift_px, bool band, const ImageView& img);
  float search_offset(const AxisState& a, int n) const;  // rotation shifts summed over the horizon
  // Line through the matched displacements (trimmed, refined); quality and result for horizon n.
  AxisResult fit_axis(const AxisState& a, int n, std::int32_t hist_sum, float offset_px, int matched);

  Config config_;
  int ring_capacity_ = 0;  // horizon_max + 1 histograms (current + N back)
  int hist_shift_ = 0;     // stored histogram = full sum >> hist_shift_ (fits uint16; 0 at 128x96 central)

  // Per-frame state kept across frames.
  AxisState axes_[2];                  // x, y
  std::vector<double> ring_t_s_;       // per slot: frame stamp
  int frames_ = 0;                     // frames stored since reset, saturating at ring_capacity_
  int head_ = 0;

  // Scratch used within one update (sized once in the constructor).
  std::vector<HistValue> right_x_;
  HeightFilter height_filter_;
  std::vector<HistValue> prev_buf_;    // compared histograms (widened, compensated)
  std::vector<HistValue> cur_buf_;
  std::vector<float> disp_;
  std::vector<std::uint8_t> valid_;
  std::vector<float> contrast_;
  std::vector<HistValue> band_tmp_;
  std::vector<HistValue> band_tmp2_;
};

}  // namespace edgeflight::edgeflow
