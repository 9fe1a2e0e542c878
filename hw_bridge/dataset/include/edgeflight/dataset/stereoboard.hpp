#pragma once
// Recorded image sequences on disk, in two layouts:
//
// 1. Stereo-board layout (TU Delft 4-gram board; the recorded dataset of the top-level README):
//    N.bmp (N = 1, 2, ...) 256x96 8-bit, the two 128x96 cameras side by side; the LEFT camera is
//    the RIGHT half (columns 128..255), the right camera the left half; "%i.bmp.tme" holds one stamp
//    [s] per line, line k belonging to k.bmp. Optional position.dat (OptiTrack, see optitrack.hpp).
//    Detected by the presence of "%i.bmp.tme".
//
// 2. Generic folder: images *.pgm / *.png / *.bmp plus a stamps file (default "stamps.txt", or
//    "times.txt"), one entry per non-empty, non-'#' line, either
//      - `STAMP`         : line k (0-based among entries) belongs to the k-th image in natural
//                          order (names compared with digit runs as numbers: 2.png < 10.png), or
//      - `NAME STAMP`    : the image file NAME (relative to the folder) with its stamp [s];
//    all lines of one file use the same form. Images are mono by default (no stereo: right empty)
//    unless SequenceOptions::side_by_side says how the halves map to the cameras.
//
// Opening scans every image file once (bytes only, no decoding) to flag byte-identical repeats,
// non-increasing stamps and too-short intervals (bursts); those frames stay in the list, flagged and counted, so the caller
// decides (the offline tools skip them; the player can replay them as recorded).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/dataset/image_io.hpp"

namespace edgeflight::dataset {

enum class Layout : std::uint8_t { kStereoBoard, kGenericFolder };
const char* to_string(Layout layout);

enum class SideBySide : std::uint8_t {
  kNone,              // mono image: left = the whole image, right empty
  kLeftIsLeftHalf,    // left camera = columns 0..w/2-1
  kLeftIsRightHalf,   // left camera = columns w/2..w-1 (the stereo board's arrangement)
};

struct SequenceOptions {
  // Generic layout only (the stereo-board layout is fixed).
  std::string stamps_file;                     // empty: "stamps.txt", then "times.txt"
  SideBySide side_by_side = SideBySide::kNone;
  bool scan_repeats = true;                    // read every file at open to flag byte-identical repeats
};

inline constexpr double kShortIntervalFraction = 0.5;

struct FrameEntry {
  std::string path;
  std::string name;               // file name inside the folder
  double stamp_s = 0.0;
  bool repeated_image = false;    // byte-identical to the previous frame's file
  bool stamp_not_increasing = false;  // stamp <= previous frame's stamp
  // 0 < stamp - previous stamp < kShortIntervalFraction * the sequence's median interval: a burst
  // from the logger (take1 has a frame 16 ms after its predecessor at a 125 ms cadence); the image
  // is real but its stamp is not when it was exposed, so a velocity from it would be wrong.
  bool interval_too_short = false;
  bool unreadable = false;        // could not be read during the scan (missing / IO error)
};

// The one rule for frames a consumer should not feed to a flow estimator (efctl flow, the dataset
// player): byte-identical repeats (false standstill), non-increasing stamps, bursts. Players that
// apply it produce the same EdgeFlow output as `efctl flow` on the folder.
inline bool skip_for_flow(const FrameEntry& f) {
  return f.repeated_image || f.stamp_not_increasing || f.interval_too_short;
}

struct Sequence {
  std::string dir;
  Layout layout = Layout::kGenericFolder;
  SideBySide side_by_side = SideBySide::kNone;
  std::vector<FrameEntry> frames;
  std::string optitrack_path;     // position.dat when present, else empty
  int repeated_images = 0;
  int non_increasing_stamps = 0;
  int short_intervals = 0;
  double median_interval_s = 0.0;  // of the positive stamp increments
  int unreadable_files = 0;
  int stamps_without_image = 0;    // stereo-board layout: stamps past the last image (not loaded)
  bool stereo() const { return side_by_side != SideBySide::kNone; }
};

// Lists the frames of `dir` (layout auto-detected). False + one-line error: missing dir, no images,
// stamps file missing / malformed / not covering every image, unknown image named in a stamps
// file, stamps that mostly do not increase (more than half the steps). Single non-increasing
// stamps are flagged per frame (skip_for_flow) and counted.
bool open_sequence(const std::string& dir, const SequenceOptions& options, Sequence& out, std::string& error);

// Median of the positive increments of `stamps_s` (Sequence::median_interval_s); 0 without any.
double median_positive_interval_s(const std::vector<double>& stamps_s);

// One decoded frame split into cameras. For mono sequences `right` is empty (width 0).
struct StereoFrame {
  GrayImage left;
  GrayImage right;
  GrayImage raw;  // the file as decoded (side by side for stereo)
};

// Decodes frame i and splits it. False + error for unreadable/corrupt files, odd width for
// side-by-side, or a size differing from `expected_width`x`expected_height` when those are > 0.
bool load_frame(const Sequence& seq, std::size_t i, StereoFrame& out, std::string& error, int expected_width = 0,
                int expected_height = 0);

// Copies columns [x0, x0 + w) of `src` into `dst` (resized). Precondition: range inside src.
void crop_columns(const GrayImage& src, int x0, int w, GrayImage& dst);

// Natural order of file names: digit runs compare as numbers ("2.bmp" < "10.bmp").
bool natural_less(const std::string& a, const std::string& b);

}  // namespace edgeflight::dataset
