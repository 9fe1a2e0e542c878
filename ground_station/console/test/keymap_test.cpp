#include "edgeflight/console/keymap.hpp"

#include <gtest/gtest.h>

#include <set>

namespace edgeflight::console {
namespace {

TEST(KeyMap, OperatorKeys) {
  EXPECT_EQ(action_for_key(key::kUp), Action::kForward);
  EXPECT_EQ(action_for_key(key::kDown), Action::kBack);
  EXPECT_EQ(action_for_key(key::kLeft), Action::kLeft);
  EXPECT_EQ(action_for_key(key::kRight), Action::kRight);
  EXPECT_EQ(action_for_key(' '), Action::kStop);
  EXPECT_EQ(action_for_key('a'), Action::kArm);
  EXPECT_EQ(action_for_key('d'), Action::kDisarm);
  EXPECT_EQ(action_for_key('e'), Action::kEngage);
  EXPECT_EQ(action_for_key('h'), Action::kHover);
  EXPECT_EQ(action_for_key('l'), Action::kLand);
  EXPECT_EQ(action_for_key('y'), Action::kConfirm);
  EXPECT_EQ(action_for_key(key::kTab), Action::kNextVehicle);
  EXPECT_EQ(action_for_key('?'), Action::kHelp);
  EXPECT_EQ(action_for_key('q'), Action::kQuit);
  EXPECT_EQ(action_for_key('Z'), Action::kNone);
}

TEST(KeyMap, EveryKeyOnceAndEveryActionReachable) {
  std::set<int> keys;
  std::set<Action> actions;
  for (const auto& b : key_bindings()) {
    EXPECT_TRUE(keys.insert(b.key).second) << "key bound twice: " << b.label;
    actions.insert(b.action);
    EXPECT_FALSE(b.description.empty());
  }
  for (int a = static_cast<int>(Action::kForward); a <= static_cast<int>(Action::kQuit); ++a) {
    EXPECT_TRUE(actions.count(static_cast<Action>(a))) << to_string(static_cast<Action>(a));
  }
}

}  // namespace
}  // namespace edgeflight::console
