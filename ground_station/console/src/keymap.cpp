#include "edgeflight/console/keymap.hpp"

namespace edgeflight::console {

const std::vector<KeyBinding>& key_bindings() {
  static const std::vector<KeyBinding> kBindings = {
      {key::kUp, Action::kForward, "Up", "reference forward +step (vx)"},
      {key::kDown, Action::kBack, "Down", "reference backward -step (vx)"},
      {key::kLeft, Action::kLeft, "Left", "reference left -step (vy)"},
      {key::kRight, Action::kRight, "Right", "reference right +step (vy)"},
      {' ', Action::kStop, "Space", "STOP: zero velocity reference at once"},
      {'a', Action::kArm, "a", "arm (press a again or y to confirm)"},
      {'d', Action::kDisarm, "d", "disarm (press d again or y to confirm)"},
      {'e', Action::kEngage, "e", "engage velocity control"},
      {'h', Action::kHover, "h", "hover (also zeroes the reference)"},
      {'l', Action::kLand, "l", "land (also zeroes the reference)"},
      {'t', Action::kTakeControl, "t", "take control of the vehicle (press t again or y to confirm)"},
      {'K', Action::kKill, "K", "KILL: stop the motors, the vehicle falls (press K again or y to confirm)"},
      {'y', Action::kConfirm, "y", "confirm pending arm/disarm/take-control/kill/quit"},
      {'n', Action::kCancel, "n", "cancel pending confirmation"},
      {key::kEscape, Action::kCancel, "Esc", "cancel pending confirmation"},
      {key::kTab, Action::kNextVehicle, "Tab", "next vehicle"},
      {key::kBackTab, Action::kPrevVehicle, "S-Tab", "previous vehicle"},
      {'?', Action::kHelp, "?", "toggle this help"},
      {'q', Action::kQuit, "q", "quit (press q again or y; vehicles hover when references lapse)"},
  };
  return kBindings;
}

Action action_for_key(int k) {
  for (const auto& b : key_bindings()) {
    if (b.key == k) return b.action;
  }
  return Action::kNone;
}

std::string_view to_string(Action a) {
  switch (a) {
    case Action::kNone: return "none";
    case Action::kForward: return "forward";
    case Action::kBack: return "back";
    case Action::kLeft: return "left";
    case Action::kRight: return "right";
    case Action::kStop: return "stop";
    case Action::kArm: return "arm";
    case Action::kDisarm: return "disarm";
    case Action::kEngage: return "engage";
    case Action::kHover: return "hover";
    case Action::kLand: return "land";
    case Action::kTakeControl: return "take-control";
    case Action::kKill: return "kill";
    case Action::kConfirm: return "confirm";
    case Action::kCancel: return "cancel";
    case Action::kNextVehicle: return "next-vehicle";
    case Action::kPrevVehicle: return "prev-vehicle";
    case Action::kHelp: return "help";
    case Action::kQuit: return "quit";
  }
  return "?";
}

}  // namespace edgeflight::console
