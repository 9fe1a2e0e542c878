#include "edgeflight/offline/protocol.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace edgeflight::offline {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

}  // namespace

std::vector<std::string> parse_session(const std::string& text) {
  std::string t = text;
  for (char& c : t) {
    if (c == ',') c = ' ';
  }
  std::istringstream in(t);
  std::vector<std::string> names;
  std::string name;
  while (in >> name) {
    if (name.find('/') != std::string::npos) {
      throw std::runtime_error("session '" + text + "': '" + name + "' is not a take folder name (no '/')");
    }
    names.push_back(name);
  }
  if (names.empty()) throw std::runtime_error("session '" + text + "': no take names");
  return names;
}

void check_sessions(const Sessions& sessions) {
  std::set<std::string> seen;
  for (const auto& s : sessions) {
    for (const auto& n : s) {
      if (!seen.insert(n).second) throw std::runtime_error("take '" + n + "' is listed in two sessions");
    }
  }
}

Sessions read_sessions_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot read the sessions file");
  Sessions out;
  std::string line;
  for (int no = 1; std::getline(f, line); ++no) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r,") == std::string::npos) continue;
    try {
      out.push_back(parse_session(line));
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ":" + std::to_string(no) + ": " + e.what());
    }
  }
  check_sessions(out);
  return out;
}

ProtocolEvaluator::ProtocolEvaluator(EvalOptions options, CalibrationProtocol protocol, Sessions sessions,
                                     std::vector<std::string> dirs, double window_s)
    : options_(std::move(options)), protocol_(protocol), sessions_(std::move(sessions)), dirs_(std::move(dirs)),
      window_s_(window_s) {
  check_sessions(sessions_);
}

std::string ProtocolEvaluator::sibling_of(const std::string& dir) const {
  const std::string name = take_name(dir);
  for (const auto& session : sessions_) {
    bool member = false;
    for (const auto& n : session) member = member || n == name;
    if (!member) continue;
    for (const auto& n : session) {
      if (n == name) continue;
      for (const auto& d : dirs_) {
        if (take_name(d) == n) return d;
      }
      fs::path folder = fs::path(dir).lexically_normal();
      if (folder.filename().empty()) folder = folder.parent_path();  // "DIR/"
      const fs::path beside = folder.parent_path() / n;
      std::error_code ec;
      if (fs::is_directory(beside, ec)) return beside.string();
    }
  }
  return "";
}

const TakeResult& ProtocolEvaluator::own(const std::string& dir) {
  auto it = own_.find(dir);
  if (it == own_.end()) {
    EvalOptions o = options_;
    o.mapping.reset();
    o.calibration_window_s = 0.0;
    it = own_.emplace(dir, evaluate_take(dir, o)).first;
  }
  return it->second;
}

TakeResult ProtocolEvaluator::evaluate(const std::string& dir) {
  const std::string given = options_.disparity_offset_px ? "offset given, " : "";
  if (protocol_ == CalibrationProtocol::kOwn) {
    TakeResult t = own(dir);
    t.calibration = given + "calibrated on its own truth (all frames)";
    return t;
  }
  const std::string sibling = sibling_of(dir);
  EvalOptions o = options_;
  std::string how;
  if (!sibling.empty()) {
    const TakeResult& cal = own(sibling);
    if (!o.disparity_offset_px) o.disparity_offset_px = cal.disparity_offset_px;
    o.mapping = ImageAxisCalibration{cal.mapping, cal.yaw_sign};
    how = given + "calibrated on " + cal.name + " (same session)";
  } else {
    o.calibration_window_s = window_s_;
    how = given + "alone in its session: calibrated on its first " + fmt("%g", window_s_) + " s, scored on the rest";
  }
  TakeResult t = evaluate_take(dir, o);
  t.calibration = how;
  return t;
}

}  // namespace edgeflight::offline
