// Cross-axis compensation of one histogram (README, "Algorithm" steps 2 and 3).
//
// The x histogram sums image rows, so content motion along y by S px replaces S of the summed rows
// and decorrelates two x histograms (likewise columns for the y histogram). Both schemes remove
// the lines (rows for Axis::kX, columns for Axis::kY) that are not in both compared frames, so the
// two histograms sum the same scene part:
//  - StripCompensation, horizon n = 1: edge strips (partial sums of the first / last k lines,
//    k <= depth) of the previous and of the current frame; the |S| lines that left the previous
//    view and the |S| that entered the current one are subtracted (linear interpolation between
//    the floor(|S|)- and ceil(|S|)-deep strips).
//  - BandCompensation, n >= 2: while the other axis moves fast and this one slowly, every frame
//    keeps the part of its histogram summed over the band of lines on the side that will leave
//    the view; a later frame is compared with it over the common lines only, so a slow axis keeps
//    a long horizon next to a fast one.
// One instance of each per axis. Buffers are sized in allocate() (configuration time); nothing
// allocates afterwards.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "edgeflight/edgeflow/config.hpp"
#include "edgeflight/edgeflow/types.hpp"

namespace edgeflight::edgeflow {

// Slots of the frame ring: head = the current frame, back(k) = the frame k frames earlier.
struct RingIndex {
  int capacity = 1;
  int head = 0;
  int back(int k) const { return (head - k + capacity) % capacity; }
};

// Latest per-frame flow of one axis (the previous frame's, until an update has measured the new one).
struct AxisMotion {
  bool valid = false;
  float flow_px = 0.f;
};

class StripCompensation {
 public:
  // depth_max = cross_compensation_px (0: no strips), max_len = histogram capacity (max_width for
  // Axis::kX), shift = the stored histograms' scaling (sum >> shift).
  void allocate(Axis axis, int depth_max, int max_len, int shift);
  // No strips in either frame.
  void reset();
  // A new frame: the current strips become the previous frame's; the new frame has none yet.
  void next_frame();
  int depth_max() const { return depth_max_; }
  // Strips of the current frame already computed.
  bool computed() const { return depth_[cur_] > 0; }
  // Depth for the other axis's latest motion (margin for acceleration); 0 when the other axis is
  // too slow to need strips or so fast that band compensation takes over.
  int depth_for(const AxisMotion& other, const Config& config) const;
  // Strips of the current frame, depth lines deep (<= depth_max; 0: none).
  void compute(const ImageView& img, GradientKind kind, int depth);
  // Subtracts from prev (previous frame) and cur (current frame) the lines that left / entered the
  // view when the other axis moved other_shift_px >= min_shift_px between the two frames and both
  // frames have strips. Horizon 1 only (the caller's check).
  void apply(float other_shift_px, float min_shift_px, int length, HistValue* prev, HistValue* cur) const;
  // Bytes of one strip set (the previous frame's is state, the current frame's scratch).
  std::size_t set_bytes() const { return strips_.size() / 2 * sizeof(std::uint16_t); }

 private:
  // side 0: the leading lines (top rows / left columns), 1: the trailing ones; k = 1..depth_max.
  std::size_t offset(int set, int side, int k) const;

  Axis axis_ = Axis::kX;
  int depth_max_ = 0;
  int max_len_ = 0;
  int shift_ = 0;
  // Two sets (previous / current frame; roles swap every frame), each 2 sides x depth_max x max_len.
  std::vector<std::uint16_t> strips_;
  int depth_[2] = {0, 0};  // lines computed in that set (0: none)
  int cur_ = 0;
};

// Scratch for BandCompensation::apply, each at least the histogram length.
struct BandScratch {
  HistValue* lines_a = nullptr;
  HistValue* lines_b = nullptr;
  float* sum = nullptr;
};

class BandCompensation {
 public:
  // capacity = ring slots, max_len = histogram capacity, shift = stored histograms' scaling.
  void allocate(Axis axis, int capacity, int max_len, int shift);
  // No band in any slot.
  void reset();
  // Keeps the band of the frame in `slot` for a later long-horizon comparison: only while this
  // axis is slow (it will want n >= 2) and the other fast; deep enough for the other axis's
  // predicted shift over the horizon this axis will want (25 % margin), capped. length = this
  // axis's histogram length, extent = the image size along the other axis. tmp: length bins.
  void store(int slot, const ImageView& img, const Config& config, const AxisMotion& own,
             const AxisMotion& other, int length, int extent, HistValue* tmp);
  // Longest horizon n >= 2 (up to the paper rule's) whose earlier frame kept a band on the side
  // the other axis's total shift S over the n frames points to, deep enough for |S| (+1 for the
  // fractional line); 0 if none. S = other_now_px (the current frame) + the other axis's per-frame
  // flows of the frames in between (other_flow_px, per slot, NaN = unknown). available = earlier
  // frames in the ring. S is returned in total_shift_px.
  int horizon(const Config& config, const AxisMotion& own, float other_now_px, const float* other_flow_px,
              const RingIndex& ring, int available, float& total_shift_px) const;
  // Compares over the common lines only: prev (the histogram of the frame in `slot`) loses its
  // band; cur becomes the current frame's histogram over the same scene lines shifted by
  // other_shift_px (from the image: full - lines before - lines after, interpolated between the
  // whole-pixel shifts). full = the current frame's full-precision histogram.
  void apply(int slot, float other_shift_px, const ImageView& img, GradientKind kind, const HistValue* full,
             int length, int extent, HistValue* prev, HistValue* cur, const BandScratch& scratch) const;
  std::size_t state_bytes() const {
    return hist_.size() * sizeof(std::uint16_t) + side_.size() + depth_.size();
  }

 private:
  Axis axis_ = Axis::kX;
  int max_len_ = 0;
  int shift_ = 0;
  // Per ring slot: that frame's band histogram (stored >> shift), the band's side (+1 last lines,
  // -1 first, 0 none) and its depth in lines.
  std::vector<std::uint16_t> hist_;
  std::vector<std::int8_t> side_;
  std::vector<std::uint8_t> depth_;
};

}  // namespace edgeflight::edgeflow
