#pragma once
// Small helpers shared by the offline commands (not part of the public API).
#include <cstddef>
#include <string>

#include "edgeflight/dataset/stereoboard.hpp"

namespace edgeflight::offline {

// Prints "efctl <cmd>: error: <message>" to stderr and throws CLI::RuntimeError(code).
[[noreturn]] void fail(const std::string& cmd, const std::string& message, int code = 1);

// Progress bar on stderr, only when stderr is a terminal. Redraws at most ~50 times per run.
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  void update(std::size_t done, std::size_t total);
  void finish();  // ends the bar's line (also done by the destructor)

 private:
  std::string label_;
  bool tty_ = false;
  int last_permille_ = -1;
  bool drawn_ = false;
};

// --side-by-side none|left-left|left-right of a generic folder; anything else fails (fail()).
dataset::SideBySide parse_side_by_side(const std::string& cmd, const std::string& s);

std::string json_number(double v);  // "null" for non-finite
std::string json_string(const std::string& s);

}  // namespace edgeflight::offline
