#pragma once
// The command kinds of the Command topic, as plain C++ for the DDS-free cores. The order is the
// order of msg::CommandKind in idl/Command.idl (the DDS adapters convert by name, and their tests
// check each kind).
#include <cstdint>
#include <string_view>

namespace edgeflight::commands {

enum class CommandKind : std::uint8_t { kArm, kDisarm, kEngage, kHover, kLand };
inline constexpr CommandKind kAllCommandKinds[] = {CommandKind::kArm, CommandKind::kDisarm, CommandKind::kEngage,
                                                  CommandKind::kHover, CommandKind::kLand};

// "ARM", "DISARM", "ENGAGE", "HOVER", "LAND"; "?" for a value outside the enum.
const char* to_string(CommandKind k);
// The lower-case form of the names above (arm, disarm, engage, hover, land), as scripts write them.
// False (and `out` untouched) for anything else.
bool parse_command(std::string_view text, CommandKind& out);

}  // namespace edgeflight::commands
