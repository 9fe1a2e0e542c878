#include "edgeflight/offline/cli_util.hpp"

#include "edgeflight/introspection/print.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace edgeflight::offline {

void fail(const std::string& cmd, const std::string& message, int code) {
  std::cerr << "efctl " << cmd << ": error: " << message << std::endl;
  throw CLI::RuntimeError(code);
}

Progress::Progress(std::string label) : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() { finish(); }

void Progress::finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

void Progress::update(std::size_t done, std::size_t total) {
  if (!tty_ || total == 0) return;
  const int permille = static_cast<int>(1000 * done / total);
  if (permille / 20 == last_permille_ / 20 && done != total) return;
  last_permille_ = permille;
  constexpr int kWidth = 30;
  const int fill = permille * kWidth / 1000;
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %zu/%zu", label_.c_str(), fill, "##############################",
               kWidth - fill, "", permille / 10, done, total);
  std::fflush(stderr);
  drawn_ = true;
}

dataset::SideBySide parse_side_by_side(const std::string& cmd, const std::string& s) {
  if (s == "none") return dataset::SideBySide::kNone;
  if (s == "left-left") return dataset::SideBySide::kLeftIsLeftHalf;
  if (s == "left-right") return dataset::SideBySide::kLeftIsRightHalf;
  fail(cmd, "--side-by-side '" + s + "' is not none|left-left|left-right");
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string json_string(const std::string& s) { return introspection::json_quote(s); }

}  // namespace edgeflight::offline
