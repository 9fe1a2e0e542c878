#include "edgeflight/console/script.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace edgeflight::console {
namespace {

Script parse(const std::string& text) { return parse_script(text, "test.yaml", ScriptLimits{}); }

// The message of the ScriptError `text` raises (empty when it parses).
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ScriptError& e) {
    return e.what();
  }
  return {};
}

TEST(Script, ParsesTheListAndTheMapForm) {
  const Script a = parse(
      "- {t: 0, command: arm}\n"
      "- {t: 1.5, velocity: [0.1, -0.3]}\n"
      "- {t: 2, vx: -0.2, vy: 0.0}\n"
      "- {t: 2, command: land}\n");
  ASSERT_EQ(a.steps.size(), 4u);
  EXPECT_EQ(a.steps[0].kind, ScriptStep::Kind::kCommand);
  EXPECT_EQ(a.steps[0].command, CommandKind::kArm);
  EXPECT_EQ(a.steps[1].kind, ScriptStep::Kind::kVelocity);
  EXPECT_DOUBLE_EQ(a.steps[1].t_s, 1.5);
  EXPECT_DOUBLE_EQ(a.steps[1].vx_m_s, 0.1);
  EXPECT_DOUBLE_EQ(a.steps[1].vy_m_s, -0.3);
  EXPECT_DOUBLE_EQ(a.steps[2].vx_m_s, -0.2);
  EXPECT_EQ(a.steps[3].command, CommandKind::kLand);
  EXPECT_EQ(a.steps[1].line, 2);
  EXPECT_DOUBLE_EQ(a.duration_s(), 2.0);

  const Script b = parse(
      "name: demo\n"
      "description: two steps\n"
      "steps:\n"
      "  - t: 0\n"
      "    command: engage\n"
      "  - t: 3\n"
      "    velocity: [0, 0.2]\n");
  EXPECT_EQ(b.name, "demo");
  ASSERT_EQ(b.steps.size(), 2u);
  EXPECT_EQ(b.steps[1].line, 6);
}

TEST(Script, ErrorsNameTheStepLineAndKey) {
  std::string e = error_of("- {t: 0, command: arm}\n- {t: 1, vz: 0.3}\n");
  EXPECT_NE(e.find("test.yaml: step 2 (line 2): vz: unknown key"), std::string::npos) << e;
  e = error_of("- {command: arm}\n");
  EXPECT_NE(e.find("step 1 (line 1): t: missing"), std::string::npos) << e;
  e = error_of("- {t: 5, command: arm}\n- {t: 4, command: engage}\n");
  EXPECT_NE(e.find("step 2 (line 2): t: value 4 is earlier than step 1's t 5"), std::string::npos) << e;
  e = error_of("- {t: 0, command: takeoff}\n");
  EXPECT_NE(e.find("command: 'takeoff' is not one of arm|disarm|engage|hover|land|take_control|kill"), std::string::npos) << e;
  e = error_of("- {t: 0, velocity: [0, 0.8]}\n");
  EXPECT_NE(e.find("velocity[1] (vy): value 0.8 outside allowed range [-0.5, 0.5] (operator.max_vy_m_s)"),
            std::string::npos)
      << e;
  e = error_of("- {t: 0, vx: 0.1}\n");
  EXPECT_NE(e.find("vy: missing"), std::string::npos) << e;
  e = error_of("- {t: 0, command: arm, vx: 0, vy: 0}\n");
  EXPECT_NE(e.find("exactly one of"), std::string::npos) << e;
  e = error_of("- {t: soon, command: arm}\n");
  EXPECT_NE(e.find("t: expected a number, got 'soon'"), std::string::npos) << e;
  e = error_of("- {t: -1, command: arm}\n");
  EXPECT_NE(e.find("t: value -1 outside allowed range"), std::string::npos) << e;
  e = error_of("- {t: 0, velocity: [0.1]}\n");
  EXPECT_NE(e.find("velocity: expected [vx, vy]"), std::string::npos) << e;
  e = error_of("- {t: 0, vx: .nan, vy: 0}\n");
  EXPECT_NE(e.find("vx: expected a finite number"), std::string::npos) << e;
  e = error_of("steps: []\n");
  EXPECT_NE(e.find("no steps"), std::string::npos) << e;
  e = error_of("name: x\nstep:\n  - {t: 0, command: arm}\n");
  EXPECT_NE(e.find("line 2: step: unknown key"), std::string::npos) << e;
  e = error_of("- [t, 0\n");
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
  e = error_of("- 3\n");
  EXPECT_NE(e.find("step 1 (line 1): expected a map"), std::string::npos) << e;
  EXPECT_THROW(load_script("/nonexistent/script.yaml", ScriptLimits{}), ScriptError);
}

TEST(Script, LimitsComeFromTheCaller) {
  ScriptLimits wide;
  wide.max_vy_m_s = 1.0;
  EXPECT_NO_THROW(parse_script("- {t: 0, velocity: [0, 0.8]}\n", "x", wide));
}

TEST(ScriptRunner, YieldsEachStepOnceInOrder) {
  ScriptRunner r(parse("- {t: 0, command: arm}\n- {t: 1, command: engage}\n- {t: 1, velocity: [0, 0.2]}\n"
                       "- {t: 4, command: land}\n"));
  auto d = r.due(0.0);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].command, CommandKind::kArm);
  EXPECT_TRUE(r.due(0.5).empty());
  d = r.due(1.2);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].command, CommandKind::kEngage);
  EXPECT_EQ(d[1].kind, ScriptStep::Kind::kVelocity);
  EXPECT_FALSE(r.finished());
  d = r.due(100.0);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_TRUE(r.finished());
  EXPECT_TRUE(r.due(200.0).empty());
}

TEST(Script, DescribeIsReadable) {
  const Script s = parse("- {t: 1, velocity: [0, 0.3]}\n- {t: 2, command: hover}\n");
  EXPECT_EQ(describe(s.steps[0]), "t=1.00 velocity vx=+0.00 vy=+0.30");
  EXPECT_EQ(describe(s.steps[1]), "t=2.00 command HOVER");
}

TEST(Script, ShippedPaperExperimentIsValid) {
  const char* src = std::getenv("EF_SOURCE_DIR");
  ASSERT_NE(src, nullptr) << "EF_SOURCE_DIR is set by ctest";
  const Script s = load_script(std::string(src) + "/deploy/scripts/paper_experiment.yaml", ScriptLimits{});
  ASSERT_GT(s.steps.size(), 10u);
  EXPECT_EQ(s.steps.front().kind, ScriptStep::Kind::kCommand);
  EXPECT_EQ(s.steps.front().command, CommandKind::kArm);
  EXPECT_EQ(s.steps.back().command, CommandKind::kDisarm);
  EXPECT_EQ(s.steps[s.steps.size() - 2].command, CommandKind::kLand);
  // Mostly sideways: more steps with vy than with vx.
  int sideways = 0, forward = 0;
  for (const auto& st : s.steps) {
    if (st.kind != ScriptStep::Kind::kVelocity) continue;
    if (st.vy_m_s != 0.0) ++sideways;
    if (st.vx_m_s != 0.0) ++forward;
  }
  EXPECT_GT(sideways, 2 * forward);
  EXPECT_GT(forward, 0);
}

}  // namespace
}  // namespace edgeflight::console
