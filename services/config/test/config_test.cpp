// Declared keys: loading (type checks, unknown keys, full key paths), validation and printing.
#include <gtest/gtest.h>

#include <array>
#include <functional>
#include <cmath>
#include <string>

#include "edgeflight/config/param.hpp"
#include "edgeflight/config/yaml.hpp"

namespace edgeflight::config {
namespace {

enum class Mode { kFast, kSlow };

struct Inner {
  int width_px = 128;
  float gain = 0.25f;
  std::array<double, 3> p_m{0.0, 0.5, -1.0};
  double min_m = 0.1;
  double max_m = 10.0;
  template <class V>
  void visit(V& v) {
    v("width_px", width_px, {.unit = "px", .min = 8, .max = 4096, .doc = "image width"});
    v("gain", gain, {.min = 0, .max = 1, .min_open = true, .doc = "gain"});
    v("p_m", p_m, {.unit = "m", .min = -2, .max = 2, .doc = "position"});
    v("min_m", min_m, {.unit = "m", .min = 0, .doc = "lower"});
    v("max_m", max_m, {.unit = "m", .min = 0, .doc = "upper"});
    v.check("max_m", max_m, max_m >= min_m, "at least $min_m");
  }
  bool operator==(const Inner&) const = default;
};

struct Outer {
  bool enabled = true;
  std::string name = "pocket \"1\"";
  std::uint64_t seed = 1;
  Mode mode = Mode::kFast;
  double rate_hz = 50.0;
  Inner camera;
  template <class V>
  void visit(V& v) {
    v.group("top", [&] {
      v("enabled", enabled, {.doc = "on"});
      v("rate_hz", rate_hz, {.unit = "Hz", .min = 1, .max = 1000, .doc = "rate"});
    });
    v("name", name, {.doc = "a name"});
    v("seed", seed, {.doc = "random seed"});
    v.choice("mode", mode, {{"fast", Mode::kFast}, {"slow", Mode::kSlow}}, {.doc = "how"});
    v.section("camera", camera);
  }
  bool operator==(const Outer&) const = default;
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(Config, EmptyTextKeepsDefaults) {
  Outer o;
  load_yaml("", "empty.yaml", o);
  EXPECT_EQ(o, Outer{});
  EXPECT_NO_THROW(validate(o));
}

TEST(Config, OverridesOnlyWhatIsGiven) {
  Outer o;
  load_yaml("top: {rate_hz: 20}\nmode: slow\ncamera:\n  width_px: 64\n  p_m: [1, 2, 0.5]\nseed: 18446744073709551615\n",
            "t.yaml", o);
  EXPECT_EQ(o.rate_hz, 20.0);
  EXPECT_EQ(o.mode, Mode::kSlow);
  EXPECT_EQ(o.camera.width_px, 64);
  EXPECT_EQ(o.camera.p_m[1], 2.0);
  EXPECT_EQ(o.seed, 18446744073709551615ull);
  EXPECT_TRUE(o.enabled);
  EXPECT_FLOAT_EQ(o.camera.gain, 0.25f);
}

TEST(Config, TypeErrorsNameFileAndFullKey) {
  Outer o;
  EXPECT_EQ(error_of([&] { load_yaml("camera: {width_px: 1.5}\n", "c.yaml", o); }),
            "c.yaml: camera.width_px: cannot read '1.5' as an integer");
  EXPECT_EQ(error_of([&] { load_yaml("camera: {width_px: 99999999999}\n", "c.yaml", o); }),
            "c.yaml: camera.width_px: value 99999999999 does not fit the key's type");
  EXPECT_EQ(error_of([&] { load_yaml("top: {enabled: maybe}\n", "c.yaml", o); }),
            "c.yaml: top.enabled: cannot read 'maybe' as a boolean (true|false)");
  EXPECT_EQ(error_of([&] { load_yaml("seed: -1\n", "c.yaml", o); }),
            "c.yaml: seed: value -1 does not fit the key's type (non-negative integer)");
  EXPECT_EQ(error_of([&] { load_yaml("camera: {p_m: [1, 2]}\n", "c.yaml", o); }),
            "c.yaml: camera.p_m: expected a list of 3 numbers, got a list of 2");
  EXPECT_EQ(error_of([&] { load_yaml("camera: {p_m: [1, x, 2]}\n", "c.yaml", o); }),
            "c.yaml: camera.p_m[1]: cannot read 'x' as a number");
  EXPECT_EQ(error_of([&] { load_yaml("camera: 3\n", "c.yaml", o); }),
            "c.yaml: camera: expected a mapping of keys, got '3'");
  EXPECT_EQ(error_of([&] { load_yaml("mode: medium\n", "c.yaml", o); }), "c.yaml: mode: 'medium' is not fast|slow");
  EXPECT_EQ(error_of([&] { load_yaml("camera: {width_px: {a: 1}}\n", "c.yaml", o); }),
            "c.yaml: camera.width_px: cannot read a mapping as an integer");
}

TEST(Config, UnknownKeysAreNamedWithTheirPath) {
  Outer o;
  EXPECT_EQ(error_of([&] { load_yaml("camera: {widht_px: 3}\ntop: {rat_hz: 1}\nother: {a: 1}\n", "u.yaml", o); }),
            "u.yaml: unknown key(s): camera.widht_px, other, top.rat_hz");
}

TEST(Config, SyntaxErrorAndNonMapping) {
  Outer o;
  EXPECT_NE(error_of([&] { load_yaml("a: [1, 2\n", "bad.yaml", o); }).find("bad.yaml: YAML syntax error"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { load_yaml("- 1\n- 2\n", "l.yaml", o); }), "l.yaml: top level must be a mapping of keys to values");
  EXPECT_THROW(load_yaml_file("/nonexistent/x.yaml", o), ConfigError);
}

TEST(Config, RangeErrorsNameTheFullPath) {
  Outer o;
  o.camera.width_px = 2;
  EXPECT_EQ(error_of([&] { validate(o, "node"); }), "node.camera.width_px: value 2 outside allowed range [8, 4096]");
  o = Outer{};
  o.camera.gain = 0.f;  // open lower bound
  EXPECT_EQ(error_of([&] { validate(o); }), "camera.gain: value 0 outside allowed range (0, 1]");
  o = Outer{};
  o.camera.p_m[2] = 3.0;
  EXPECT_EQ(error_of([&] { validate(o); }), "camera.p_m[2]: value 3 outside allowed range [-2, 2]");
  o = Outer{};
  o.rate_hz = std::nan("");
  EXPECT_EQ(error_of([&] { validate(o); }), "top.rate_hz: value nan outside allowed range [1, 1000]");
  o = Outer{};
  o.camera.max_m = 0.05;
  EXPECT_EQ(error_of([&] { validate(o, "x"); }), "x.camera.max_m: value 0.05 not allowed: at least x.camera.min_m");
}

TEST(Config, PrintShowsValuesAndDeclarations) {
  const std::string text = to_yaml(Outer{});
  EXPECT_NE(text.find("top:\n  enabled: true  # on\n  rate_hz: 50.0  # rate  [Hz] range [1, 1000]\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("name: \"pocket \\\"1\\\"\"  # a name\n"), std::string::npos) << text;
  EXPECT_NE(text.find("mode: fast  # how  one of fast|slow\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  p_m: [0.0, 0.5, -1.0]  # position  [m] range [-2, 2]\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  min_m: 0.1  # lower  [m] range >= 0\n"), std::string::npos) << text;
}

TEST(Config, PrintLoadPrintRoundTrip) {
  Outer o;
  o.enabled = false;
  o.name = "a\\b: c";
  o.seed = 123456789012345ull;
  o.mode = Mode::kSlow;
  o.rate_hz = 1.0 / 3.0;
  o.camera.gain = 0.1f;
  o.camera.p_m = {1e-7, -0.3, 1.9};
  const std::string first = to_yaml(o);
  Outer back;
  load_yaml(first, "printed", back);
  EXPECT_EQ(back, o);
  EXPECT_EQ(to_yaml(back), first);
}

}  // namespace
}  // namespace edgeflight::config
