#pragma once
// The ncurses screen: non-blocking key reads (the executor is single-threaded, so a timer polls)
// and drawing of what the console core renders as text. Only the executable links curses.
#include <cstdint>
#include <string>
#include <vector>

#include "edgeflight/console/console.hpp"

struct screen;  // curses' SCREEN, without including curses (its macros) everywhere

namespace edgeflight::console {

class Screen {
 public:
  Screen();   // takes over the terminal; throws std::runtime_error without a usable one
  ~Screen();  // gives it back
  Screen(const Screen&) = delete;
  Screen& operator=(const Screen&) = delete;

  // Keys pressed since the last call, as console key codes (see keymap.hpp).
  std::vector<int> read_keys();
  // `header`: one line about this console (domain, script); `log`: newest log line, may be empty.
  void draw(const Console& console, std::uint64_t now_ns, const std::string& header, const std::string& log);

 private:
  bool colors_ = false;
  ::screen* screen_ = nullptr;
};

}  // namespace edgeflight::console
