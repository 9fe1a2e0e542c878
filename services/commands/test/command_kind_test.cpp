#include "edgeflight/commands/command_kind.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace edgeflight::commands {
namespace {

TEST(CommandKind, NamesAreDistinctUpperCase) {
  std::set<std::string> seen;
  for (const CommandKind k : kAllCommandKinds) {
    const std::string name = to_string(k);
    EXPECT_NE(name, "?");
    for (const char c : name) EXPECT_TRUE(c >= 'A' && c <= 'Z') << name;
    EXPECT_TRUE(seen.insert(name).second) << name;
  }
  EXPECT_STREQ(to_string(CommandKind::kEngage), "ENGAGE");
  EXPECT_STREQ(to_string(static_cast<CommandKind>(200)), "?");
}

TEST(CommandKind, ParsesLowerCaseNamesOnly) {
  for (const CommandKind k : kAllCommandKinds) {
    std::string lower = to_string(k);
    for (char& c : lower) c = static_cast<char>(c - 'A' + 'a');
    CommandKind out = k == CommandKind::kArm ? CommandKind::kLand : CommandKind::kArm;
    ASSERT_TRUE(parse_command(lower, out)) << lower;
    EXPECT_EQ(out, k);
  }
  CommandKind out = CommandKind::kHover;
  for (const char* bad : {"", "ARM", "arm ", "ar", "takeoff", "lane"}) {
    EXPECT_FALSE(parse_command(bad, out)) << bad;
    EXPECT_EQ(out, CommandKind::kHover) << "untouched after '" << bad << "'";
  }
}

}  // namespace
}  // namespace edgeflight::commands
