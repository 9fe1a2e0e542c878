#pragma once
// Flight scripts: a timed list of commands and velocity references in YAML.
//
//   name: sideways steps          # optional (only in the map form)
//   description: ...              # optional
//   steps:                        # or the list alone as the whole document
//     - {t: 0.0, command: arm}            # arm | disarm | engage | hover | land | take_control | kill
//     - {t: 3.0, velocity: [0.0, 0.3]}    # [vx, vy] m/s, body frame (x forward, y right)
//     - {t: 8.0, vx: 0.0, vy: -0.3}       # the same, as two keys (both required)
//
// t is seconds since the script started; it never decreases. Each step has exactly one of
// command / velocity / vx+vy. Errors name the step (1-based), its line and the key.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "edgeflight/console/types.hpp"

namespace edgeflight::console {

class ScriptError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct ScriptLimits {
  double max_vx_m_s = 0.5;  // the operator limits; a script may not exceed them
  double max_vy_m_s = 0.5;
  double max_t_s = 24 * 3600.0;
};

struct ScriptStep {
  enum class Kind { kCommand, kVelocity };
  double t_s = 0.0;
  Kind kind = Kind::kCommand;
  CommandKind command = CommandKind::kHover;
  double vx_m_s = 0.0;
  double vy_m_s = 0.0;
  int line = 0;  // 1-based line in the file, for messages
};

struct Script {
  std::string name;
  std::string description;
  std::string origin;  // file name
  std::vector<ScriptStep> steps;
  double duration_s() const { return steps.empty() ? 0.0 : steps.back().t_s; }
};

// Throws ScriptError with "origin: step N (line L): key: what is wrong".
Script parse_script(const std::string& yaml_text, const std::string& origin, const ScriptLimits& limits);
Script load_script(const std::string& path, const ScriptLimits& limits);

// One line per step, e.g. "t=3.00 velocity vx=+0.00 vy=+0.30"; for --check and the event log.
std::string describe(const ScriptStep& step);

class ScriptRunner {
 public:
  explicit ScriptRunner(Script script);
  // Steps due by script time `t_s` that were not returned before, in script order.
  std::vector<ScriptStep> due(double t_s);
  bool finished() const { return next_ >= script_.steps.size(); }
  std::size_t next_index() const { return next_; }
  const Script& script() const { return script_; }

 private:
  Script script_;
  std::size_t next_ = 0;
};

}  // namespace edgeflight::console
