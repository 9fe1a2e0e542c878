#include "edgeflight/console/script.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace edgeflight::console {

namespace {

class StepContext {
 public:
  StepContext(const std::string& origin, std::size_t index, int line)
      : prefix_(origin + ": step " + std::to_string(index + 1) + " (line " + std::to_string(line) + ")") {}
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScriptError(prefix_ + ": " + key + ": " + what);
  }
  [[noreturn]] void fail(const std::string& what) const { throw ScriptError(prefix_ + ": " + what); }

 private:
  std::string prefix_;
};

std::string text_of(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

double number(const StepContext& ctx, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) ctx.fail(key, "expected a number, got " + text_of(n));
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    ctx.fail(key, "expected a number, got " + text_of(n));
  }
  if (!std::isfinite(v)) ctx.fail(key, "expected a finite number, got " + text_of(n));
  return v;
}

void check_limit(const StepContext& ctx, const std::string& key, double v, double limit, const char* limit_key) {
  if (std::fabs(v) > limit + 1e-9) {
    std::ostringstream os;
    os << "value " << v << " outside allowed range [" << -limit << ", " << limit << "] (" << limit_key << ")";
    ctx.fail(key, os.str());
  }
}

ScriptStep parse_step(const YAML::Node& n, std::size_t index, const std::string& origin,
                      const ScriptLimits& limits) {
  const int line = n.Mark().line + 1;
  const StepContext ctx(origin, index, line);
  if (!n.IsMap()) ctx.fail("expected a map like {t: 1.0, command: arm}, got " + text_of(n));
  static const std::set<std::string> kKeys = {"t", "command", "velocity", "vx", "vy"};
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (kKeys.count(k) == 0) ctx.fail(k, "unknown key (allowed: t, command, velocity, vx, vy)");
  }
  ScriptStep s;
  s.line = line;
  if (!n["t"]) ctx.fail("t", "missing (seconds since the script started)");
  s.t_s = number(ctx, n["t"], "t");
  if (s.t_s < 0 || s.t_s > limits.max_t_s) {
    std::ostringstream os;
    os << "value " << s.t_s << " outside allowed range [0, " << limits.max_t_s << "]";
    ctx.fail("t", os.str());
  }
  const bool has_cmd = static_cast<bool>(n["command"]);
  const bool has_vel = static_cast<bool>(n["velocity"]);
  const bool has_xy = n["vx"] || n["vy"];
  if (int(has_cmd) + int(has_vel) + int(has_xy) != 1) {
    ctx.fail("needs exactly one of 'command', 'velocity: [vx, vy]' or 'vx' + 'vy'");
  }
  if (has_cmd) {
    const YAML::Node c = n["command"];
    if (!c.IsScalar() || !parse_command(c.Scalar(), s.command)) {
      ctx.fail("command", text_of(c) + " is not one of arm|disarm|engage|hover|land|take_control|kill");
    }
    s.kind = ScriptStep::Kind::kCommand;
    return s;
  }
  s.kind = ScriptStep::Kind::kVelocity;
  if (has_vel) {
    const YAML::Node v = n["velocity"];
    if (!v.IsSequence() || v.size() != 2) ctx.fail("velocity", "expected [vx, vy], got " + text_of(v));
    s.vx_m_s = number(ctx, v[0], "velocity[0] (vx)");
    s.vy_m_s = number(ctx, v[1], "velocity[1] (vy)");
  } else {
    if (!n["vx"]) ctx.fail("vx", "missing (give both vx and vy, or velocity: [vx, vy])");
    if (!n["vy"]) ctx.fail("vy", "missing (give both vx and vy, or velocity: [vx, vy])");
    s.vx_m_s = number(ctx, n["vx"], "vx");
    s.vy_m_s = number(ctx, n["vy"], "vy");
  }
  check_limit(ctx, has_vel ? "velocity[0] (vx)" : "vx", s.vx_m_s, limits.max_vx_m_s, "operator.max_vx_m_s");
  check_limit(ctx, has_vel ? "velocity[1] (vy)" : "vy", s.vy_m_s, limits.max_vy_m_s, "operator.max_vy_m_s");
  return s;
}

}  // namespace

namespace {

Script parse_document(const std::string& yaml_text, const std::string& origin, const ScriptLimits& limits) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScriptError(origin + ": not valid YAML: " + e.what());
  }
  Script script;
  script.origin = origin;
  YAML::Node steps;
  if (root.IsSequence()) {
    steps = root;
  } else if (root.IsMap()) {
    for (const auto& kv : root) {
      const std::string k = kv.first.as<std::string>();
      if (k != "name" && k != "description" && k != "steps") {
        throw ScriptError(origin + ": line " + std::to_string(kv.first.Mark().line + 1) + ": " + k +
                          ": unknown key (allowed at the top: name, description, steps)");
      }
    }
    if (root["name"]) script.name = root["name"].as<std::string>("");
    if (root["description"]) script.description = root["description"].as<std::string>("");
    steps = root["steps"];
    if (!steps) throw ScriptError(origin + ": steps: missing (a list of {t:, command:} / {t:, velocity:})");
    if (!steps.IsSequence()) throw ScriptError(origin + ": steps: expected a list, got " + text_of(steps));
  } else {
    throw ScriptError(origin + ": expected a list of steps or a map with 'steps', got " + text_of(root));
  }
  if (steps.size() == 0) throw ScriptError(origin + ": steps: the script has no steps");
  script.steps.reserve(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    ScriptStep s = parse_step(steps[i], i, origin, limits);
    if (!script.steps.empty() && s.t_s < script.steps.back().t_s) {
      std::ostringstream os;
      os << origin << ": step " << i + 1 << " (line " << s.line << "): t: value " << s.t_s
         << " is earlier than step " << i << "'s t " << script.steps.back().t_s << " (t never decreases)";
      throw ScriptError(os.str());
    }
    script.steps.push_back(s);
  }
  return script;
}

}  // namespace

Script parse_script(const std::string& yaml_text, const std::string& origin, const ScriptLimits& limits) {
  try {
    return parse_document(yaml_text, origin, limits);
  } catch (const YAML::Exception& e) {  // e.g. a key that is itself a list
    throw ScriptError(origin + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Script load_script(const std::string& path, const ScriptLimits& limits) {
  std::ifstream in(path);
  if (!in) throw ScriptError(path + ": cannot open the script");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_script(text.str(), path, limits);
}

std::string describe(const ScriptStep& step) {
  char buf[96];
  if (step.kind == ScriptStep::Kind::kCommand) {
    std::snprintf(buf, sizeof buf, "t=%.2f command %s", step.t_s, std::string(to_string(step.command)).c_str());
  } else {
    std::snprintf(buf, sizeof buf, "t=%.2f velocity vx=%+.2f vy=%+.2f", step.t_s, step.vx_m_s, step.vy_m_s);
  }
  return buf;
}

ScriptRunner::ScriptRunner(Script script) : script_(std::move(script)) {}

std::vector<ScriptStep> ScriptRunner::due(double t_s) {
  std::vector<ScriptStep> out;
  while (next_ < script_.steps.size() && script_.steps[next_].t_s <= t_s) out.push_back(script_.steps[next_++]);
  return out;
}

}  // namespace edgeflight::console
