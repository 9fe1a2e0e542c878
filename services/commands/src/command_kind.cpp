#include "edgeflight/commands/command_kind.hpp"

namespace edgeflight::commands {

const char* to_string(CommandKind k) {
  switch (k) {
    case CommandKind::kArm: return "ARM";
    case CommandKind::kDisarm: return "DISARM";
    case CommandKind::kEngage: return "ENGAGE";
    case CommandKind::kHover: return "HOVER";
    case CommandKind::kLand: return "LAND";
  }
  return "?";
}

bool parse_command(std::string_view text, CommandKind& out) {
  for (const CommandKind k : kAllCommandKinds) {
    const std::string_view name = to_string(k);
    if (name.size() != text.size()) continue;
    bool same = true;
    for (std::size_t i = 0; i < name.size() && same; ++i) same = text[i] == name[i] - 'A' + 'a';
    if (same) {
      out = k;
      return true;
    }
  }
  return false;
}

}  // namespace edgeflight::commands
