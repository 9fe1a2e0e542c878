#pragma once
// Keys → actions, without a terminal: the screen turns curses key codes into these codes, tests
// feed them directly. One table gives both the mapping and the help text.
#include <string_view>
#include <vector>

namespace edgeflight::console {

// Printable keys are their character code; special keys live above 0xFFFF.
namespace key {
inline constexpr int kUp = 0x10001;
inline constexpr int kDown = 0x10002;
inline constexpr int kLeft = 0x10003;
inline constexpr int kRight = 0x10004;
inline constexpr int kBackTab = 0x10005;
inline constexpr int kTab = '\t';
inline constexpr int kEscape = 27;
inline constexpr int kEnter = '\n';
}  // namespace key

enum class Action {
  kNone,
  kForward,       // vx + step
  kBack,          // vx - step
  kLeft,          // vy - step (body y points right)
  kRight,         // vy + step
  kStop,          // zero reference at once
  kArm,           // needs confirmation
  kDisarm,        // needs confirmation
  kEngage,
  kHover,
  kLand,
  kTakeControl,   // needs confirmation: takes control from whoever holds it
  kKill,          // needs confirmation: emergency motor stop, also in the air
  kConfirm,       // 'y': confirms a pending arm/disarm/take-control/kill/quit
  kCancel,        // 'n' / Esc: drops it
  kNextVehicle,
  kPrevVehicle,
  kHelp,
  kQuit,          // needs confirmation
};

struct KeyBinding {
  int key;
  Action action;
  std::string_view label;        // how the help shows the key
  std::string_view description;
};

const std::vector<KeyBinding>& key_bindings();
Action action_for_key(int key);  // kNone for unbound keys
std::string_view to_string(Action a);

}  // namespace edgeflight::console
