#pragma once
// The evaluation protocol of `efctl eval`: where a take's board calibration (disparity offset)
// and image-axis mapping come from, so that no take is scored with a calibration fitted on its
// own ground truth (README "Calibration protocol").
//
//  - session (default): takes recorded in one OptiTrack session share the board's mounting and
//    the motion-capture frame. A take with a sibling is calibrated on the FIRST other take of its
//    session (in the session's listed order) that exists: that take's own-truth offset and mapping
//    are applied to this one unchanged. A take alone in its session is calibrated on its first
//    `window_s` seconds (offset and mapping) and scored on the frames after them.
//  - own: every take calibrated on all of its own truth (optimistic: the truth scores itself).
//
// Sessions are groups of take folder NAMES (take3,take4). A sibling is looked up among the
// evaluated folders first, then beside the take (same parent folder).
#include <map>
#include <string>
#include <vector>

#include "edgeflight/offline/eval.hpp"

namespace edgeflight::offline {

enum class CalibrationProtocol { kSession, kOwn };

using Sessions = std::vector<std::vector<std::string>>;

// "take3,take4" (commas or spaces) -> one session. Throws std::runtime_error on an empty list or
// a name with a path separator.
std::vector<std::string> parse_session(const std::string& text);
// One session per line (`#` comments, blank lines ignored). Throws std::runtime_error (unreadable
// file, bad line with its number, a take in two sessions).
Sessions read_sessions_file(const std::string& path);
// Throws std::runtime_error when a take name appears in two sessions.
void check_sessions(const Sessions& sessions);

class ProtocolEvaluator {
 public:
  // `dirs`: every take folder of the run (siblings are found among them first).
  ProtocolEvaluator(EvalOptions options, CalibrationProtocol protocol, Sessions sessions, std::vector<std::string> dirs,
                    double window_s = 10.0);
  // Throws std::runtime_error (one line) like evaluate_take.
  TakeResult evaluate(const std::string& dir);

 private:
  // The take evaluated on its own truth (cached: it calibrates its siblings).
  const TakeResult& own(const std::string& dir);
  std::string sibling_of(const std::string& dir) const;  // "" when alone

  EvalOptions options_;
  CalibrationProtocol protocol_;
  Sessions sessions_;
  std::vector<std::string> dirs_;
  double window_s_;
  std::map<std::string, TakeResult> own_;
};

}  // namespace edgeflight::offline
