#include "edgeflight/runtime/config.hpp"

#include <gtest/gtest.h>

namespace edgeflight::runtime {
namespace {

struct Example {
  int half_window = 9;
  double gain = 0.5;
  bool enabled = true;
  std::string name = "default";
  void validate() const {
    require_range("example.half_window", half_window, 1, 64);
    require_range("example.gain", gain, 0.0, 1.0);
  }
  void load(YamlOverrides& y) {
    y.get("example.half_window", half_window);
    y.get("example.gain", gain);
    y.get("example.enabled", enabled);
    y.get("example.name", name);
  }
};

TEST(Config, NoFileKeepsDefaults) {
  YamlOverrides y;
  Example e;
  e.load(y);
  EXPECT_EQ(e.half_window, 9);
  EXPECT_DOUBLE_EQ(e.gain, 0.5);
  EXPECT_NO_THROW(y.reject_unknown());
}

TEST(Config, OverridesOnlyWhatIsGiven) {
  auto y = YamlOverrides::from_string("example:\n  half_window: 12\n  name: abc\n");
  Example e;
  e.load(y);
  EXPECT_EQ(e.half_window, 12);
  EXPECT_EQ(e.name, "abc");
  EXPECT_DOUBLE_EQ(e.gain, 0.5);
  EXPECT_TRUE(e.enabled);
  EXPECT_NO_THROW(y.reject_unknown());
}

TEST(Config, WrongTypeNamesKeyAndValue) {
  auto y = YamlOverrides::from_string("example:\n  half_window: twelve\n", "cfg.yaml");
  Example e;
  try {
    e.load(y);
    FAIL() << "no error";
  } catch (const ConfigError& err) {
    const std::string msg = err.what();
    EXPECT_NE(msg.find("cfg.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("example.half_window"), std::string::npos) << msg;
    EXPECT_NE(msg.find("twelve"), std::string::npos) << msg;
  }
}

TEST(Config, IntegerOverflowRejected) {
  auto y = YamlOverrides::from_string("v: 70000\n");
  std::uint16_t v = 1;
  EXPECT_THROW(y.get("v", v), ConfigError);
  EXPECT_EQ(v, 1);
}

TEST(Config, RangeValidationNamesKeyValueAndRange) {
  auto y = YamlOverrides::from_string("example:\n  gain: 3.5\n");
  Example e;
  e.load(y);
  try {
    e.validate();
    FAIL() << "no error";
  } catch (const ConfigError& err) {
    EXPECT_STREQ(err.what(), "example.gain: value 3.5 outside allowed range [0, 1]");
  }
}

TEST(Config, NanIsOutOfRange) {
  EXPECT_THROW(require_range("k", std::nan(""), 0.0, 1.0), ConfigError);
}

TEST(Config, UnknownKeysReported) {
  auto y = YamlOverrides::from_string("example:\n  half_windw: 3\n  gain: 0.1\nother: 1\n");
  Example e;
  e.load(y);
  try {
    y.reject_unknown();
    FAIL() << "no error";
  } catch (const ConfigError& err) {
    const std::string msg = err.what();
    EXPECT_NE(msg.find("example.half_windw"), std::string::npos) << msg;
    EXPECT_NE(msg.find("other"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("example.gain"), std::string::npos) << msg;
  }
}

TEST(Config, SyntaxErrorGivesLine) {
  try {
    YamlOverrides::from_string("a: 1\nb: [1, 2\n", "bad.yaml");
    FAIL();
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("bad.yaml: YAML syntax error"), std::string::npos) << err.what();
  }
}

TEST(Config, MissingFile) {
  EXPECT_THROW(YamlOverrides::from_file("/nonexistent/x.yaml"), ConfigError);
}

TEST(Config, TopLevelMustBeMapping) {
  EXPECT_THROW(YamlOverrides::from_string("- 1\n- 2\n"), ConfigError);
}

}  // namespace
}  // namespace edgeflight::runtime
