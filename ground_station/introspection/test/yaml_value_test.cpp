// Values from YAML/JSON: every EdgeFlight type round-trips through encode_cdr and the decoder, and
// each kind of bad input gives one error naming the field path. Field paths for efctl echo --field.
#include <gtest/gtest.h>

#include <string>

#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/field_path.hpp"
#include "edgeflight/introspection/print.hpp"
#include "edgeflight/introspection/yaml_value.hpp"

namespace ei = edgeflight::introspection;

namespace {

const ei::TypeRegistry& reg() { return ei::builtin_registry(); }

// YAML flow text giving every field of `t` a distinct non-zero value, derived from the type model
// (so that a new field is covered without editing this test).
class SampleText {
 public:
  std::string of_struct(const std::string& name) {
    const ei::StructDef* s = reg().find_struct(name);
    std::string out = "{";
    for (const auto& f : s->fields) out += (out.size() > 1 ? ", " : "") + f.name + ": " + of(f.type);
    return out + "}";
  }

 private:
  std::string of(const ei::TypeSpec& t) {
    ++n_;
    switch (t.kind) {
      case ei::TypeSpec::Kind::kPrimitive: return primitive(t.primitive);
      case ei::TypeSpec::Kind::kString: {
        std::string s = "s" + std::to_string(n_) + " x";
        if (t.bound != 0 && s.size() > t.bound) s.resize(t.bound);
        return "\"" + s + "\"";
      }
      case ei::TypeSpec::Kind::kEnum: return reg().find_enum(t.name)->enumerators.back().first;
      case ei::TypeSpec::Kind::kStruct: return of_struct(t.name);
      case ei::TypeSpec::Kind::kSequence: {
        const std::uint32_t count = t.bound == 0 ? 3 : std::min<std::uint32_t>(t.bound, 3);
        std::string out = "[";
        for (std::uint32_t k = 0; k < count; ++k) out += (k ? ", " : "") + of(*t.element);
        return out + "]";
      }
      case ei::TypeSpec::Kind::kArray: return array(t, 0);
    }
    return "";
  }
  std::string array(const ei::TypeSpec& t, std::size_t dim) {
    std::string out = "[";
    for (std::uint32_t k = 0; k < t.dims[dim]; ++k)
      out += (k ? ", " : "") + (dim + 1 == t.dims.size() ? of(*t.element) : array(t, dim + 1));
    return out + "]";
  }
  std::string primitive(ei::Primitive p) {
    switch (p) {
      case ei::Primitive::kBool: return "true";
      case ei::Primitive::kFloat32:
      case ei::Primitive::kFloat64: return std::to_string(n_) + ".1";  // not exact in float: rounding is checked
      case ei::Primitive::kOctet:
      case ei::Primitive::kUInt8: return std::to_string(n_ % 250 + 1);
      case ei::Primitive::kChar:
      case ei::Primitive::kInt8:
      case ei::Primitive::kInt16:
      case ei::Primitive::kInt32:
      case ei::Primitive::kInt64: return "-" + std::to_string(n_ % 100 + 1);
      default: return std::to_string(n_ + 1000);
    }
  }
  int n_ = 0;
};

ei::Value round_trip(const std::string& type, const ei::Value& v) {
  std::vector<std::uint8_t> bytes;
  std::string error;
  EXPECT_TRUE(ei::encode_cdr(reg(), type, v, bytes, error)) << type << ": " << error;
  const auto d = ei::decode_cdr(reg(), type, bytes);
  EXPECT_TRUE(d.ok) << type << ": " << d.error;
  EXPECT_EQ(d.consumed, bytes.size());
  return d.value;
}

std::string error_of(const std::string& type, const std::string& text) {
  const auto r = ei::value_from_yaml(reg(), type, text);
  EXPECT_FALSE(r.ok) << text;
  return r.error;
}

}  // namespace

TEST(YamlValue, EveryTypeRoundTripsThroughTheDecoder) {
  const auto names = reg().struct_names();
  ASSERT_GE(names.size(), 10u);
  for (const auto& type : names) {
    SCOPED_TRACE(type);
    const std::string text = SampleText().of_struct(type);
    const auto r = ei::value_from_yaml(reg(), type, text);
    ASSERT_TRUE(r.ok) << text << "\n" << r.error;
    EXPECT_EQ(r.given.size(), reg().find_struct(type)->fields.size());
    const ei::Value decoded = round_trip(type, r.value);
    EXPECT_TRUE(decoded == r.value) << text << "\n" << ei::to_json(decoded);
    EXPECT_FALSE(decoded == ei::zero_value(reg(), type)) << "the sample text sets nothing";
    // efctl echo --json output is accepted back as input, to the same value.
    const auto again = ei::value_from_yaml(reg(), type, ei::to_json(decoded));
    ASSERT_TRUE(again.ok) << again.error;
    EXPECT_TRUE(again.value == decoded);
  }
}

TEST(YamlValue, MissingFieldsAreZeroAndEncodable) {
  for (const auto& type : reg().struct_names()) {
    for (const char* text : {"", "{}"}) {
      const auto r = ei::value_from_yaml(reg(), type, text);
      ASSERT_TRUE(r.ok) << type << ": " << r.error;
      EXPECT_TRUE(r.given.empty());
      EXPECT_TRUE(r.value == ei::zero_value(reg(), type));
      EXPECT_TRUE(round_trip(type, r.value) == r.value) << type;
    }
  }
}

TEST(YamlValue, VelocityReferenceFromYamlAndJsonHasExactlyTheValues) {
  const std::string type = "edgeflight::msg::VelocityReference";
  for (const char* text : {"{v_B_m_s: [0.5, -0.25, 0], ttl_s: 2, issuer: gs1, seq: 7}",
                           R"({"v_B_m_s": [0.5, -0.25, 0], "ttl_s": 2.0, "issuer": "gs1", "seq": 7})",
                           "v_B_m_s: [0.5, -0.25, 0]\nttl_s: 2\nissuer: gs1\nseq: 7\n"}) {
    const auto r = ei::value_from_yaml(reg(), type, text);
    ASSERT_TRUE(r.ok) << r.error;
    const ei::Value v = round_trip(type, r.value);
    EXPECT_EQ(v.find("v_B_m_s.0")->f, 0.5);
    EXPECT_EQ(v.find("v_B_m_s.1")->f, -0.25);
    EXPECT_EQ(v.find("v_B_m_s.2")->f, 0.0);
    EXPECT_EQ(v.find("ttl_s")->f, 2.0);
    EXPECT_EQ(v.find("issuer")->s, "gs1");
    EXPECT_EQ(v.find("seq")->u, 7u);
    EXPECT_EQ(v.find("stamp_ns")->u, 0u);
    EXPECT_EQ(r.given, (std::vector<std::string>{"v_B_m_s", "ttl_s", "issuer", "seq"}));
  }
  const auto cmd = ei::value_from_yaml(reg(), "edgeflight::msg::Command", "{kind: CMD_LAND, issuer: me}");
  ASSERT_TRUE(cmd.ok) << cmd.error;
  const ei::Value c = round_trip("edgeflight::msg::Command", cmd.value);
  EXPECT_EQ(c.find("kind")->s, "CMD_LAND");
  EXPECT_EQ(c.find("kind")->u, 4u);
}

TEST(YamlValue, EachBadInputNamesTheFieldPath) {
  const std::string ref = "edgeflight::msg::VelocityReference";
  const std::string cmd = "edgeflight::msg::Command";
  EXPECT_EQ(error_of(ref, "{v_B_m_s: [1, fast, 0]}"), "v_B_m_s[1]: expected a number, got fast");
  EXPECT_EQ(error_of(ref, R"({"ttl_s": "2"})"), "ttl_s: expected a number, got \"2\"");
  EXPECT_EQ(error_of(ref, "{ttl_s: .nan}"), "ttl_s: .nan is not a finite double");
  EXPECT_EQ(error_of(ref, "{ttl_s: -inf}"), "ttl_s: -inf is not a finite double");
  EXPECT_EQ(error_of(ref, "{ttl_s: 1e999}"), "ttl_s: 1e999 is not a finite double");
  EXPECT_EQ(error_of(ref, "{ttl_s: [1]}"), "ttl_s: expected a number, got a list");
  EXPECT_EQ(error_of(ref, "{speed: 1}"),
            "speed: unknown field of edgeflight::msg::VelocityReference (fields: stamp_ns, seq, v_B_m_s, ttl_s, issuer)");
  EXPECT_EQ(error_of(ref, "{seq: 4294967296}"), "seq: 4294967296 is out of range for unsigned long (0..4294967295)");
  EXPECT_EQ(error_of(ref, "{seq: -1}"), "seq: -1 is out of range for unsigned long (0..4294967295)");
  EXPECT_EQ(error_of(ref, "{seq: 1.5}"), "seq: expected an integer, got 1.5");
  EXPECT_EQ(error_of(ref, "{stamp_ns: 99999999999999999999}"),
            "stamp_ns: 99999999999999999999 is out of range for unsigned long long (0..18446744073709551615)");
  EXPECT_EQ(error_of(ref, "{issuer: " + std::string(64, 'a') + "}"),
            "issuer: string of 64 characters is over its bound of 63");
  EXPECT_EQ(error_of(ref, "{v_B_m_s: [1, 2]}"), "v_B_m_s: array needs 3 elements, got 2");
  EXPECT_EQ(error_of(ref, "{seq: 1, seq: 2}").substr(0, 4), "seq:");
  EXPECT_EQ(error_of(cmd, "{kind: CMD_FLY}"),
            "kind: unknown edgeflight::msg::CommandKind CMD_FLY (one of CMD_ARM, CMD_DISARM, CMD_ENGAGE, CMD_HOVER, "
            "CMD_LAND, CMD_TAKE_CONTROL, CMD_KILL)");
  EXPECT_EQ(error_of(cmd, "{kind: 9}").substr(0, 40), "kind: unknown edgeflight::msg::CommandKi");
  EXPECT_EQ(error_of(cmd, "[1, 2]"), "expected a mapping of edgeflight::msg::Command's fields, got a list");
  EXPECT_EQ(error_of(cmd, "{kind: [").substr(0, 21), "not valid YAML or JSO");
  EXPECT_EQ(error_of("edgeflight::msg::Nope", "{}"), "unknown type 'edgeflight::msg::Nope'");
  // Every bounded sequence of the EdgeFlight types over its bound.
  for (const auto& type : reg().struct_names()) {
    for (const auto& f : reg().find_struct(type)->fields) {
      if (f.type.kind != ei::TypeSpec::Kind::kSequence || f.type.bound == 0) continue;
      std::string items;
      for (std::uint32_t k = 0; k <= f.type.bound; ++k) items += k ? ", 0" : "0";
      const std::string e = error_of(type, "{" + f.name + ": [" + items + "]}");
      EXPECT_EQ(e, f.name + ": sequence of " + std::to_string(f.type.bound + 1) + " elements is over its bound of " +
                       std::to_string(f.type.bound));
    }
  }
  EXPECT_EQ(error_of("edgeflight::msg::Heartbeat", "{state: NODE_ACTIVE, uptime_s: x}"),
            "uptime_s: expected a number, got x");
}

TEST(FieldPath, ChecksAgainstTheTypeAndSelects) {
  const std::string ref = "edgeflight::msg::VelocityReference";
  ei::FieldPath p;
  std::string error;
  ASSERT_TRUE(ei::parse_field_path(reg(), ref, "v_B_m_s[1]", p, error)) << error;
  EXPECT_EQ(p.steps, (std::vector<std::string>{"v_B_m_s", "1"}));
  ASSERT_TRUE(ei::parse_field_path(reg(), ref, "v_B_m_s.2", p, error)) << error;
  EXPECT_FALSE(ei::parse_field_path(reg(), ref, "v_B_m_s[3]", p, error));
  EXPECT_EQ(error, "field 'v_B_m_s[3]': index 3 past the end of v_B_m_s (3 elements)");
  EXPECT_FALSE(ei::parse_field_path(reg(), ref, "vx", p, error));
  EXPECT_EQ(error, "field 'vx': edgeflight::msg::VelocityReference has no field 'vx' (fields: stamp_ns, seq, "
                   "v_B_m_s, ttl_s, issuer)");
  EXPECT_FALSE(ei::parse_field_path(reg(), ref, "ttl_s.x", p, error));
  EXPECT_EQ(error, "field 'ttl_s.x': ttl_s has no field 'x'");
  EXPECT_FALSE(ei::parse_field_path(reg(), ref, "v_B_m_s[1", p, error));
  EXPECT_FALSE(ei::parse_field_path(reg(), ref, "a..b", p, error));
  EXPECT_FALSE(ei::parse_field_path(reg(), ref, "", p, error));

  const auto r = ei::value_from_yaml(reg(), ref, "{v_B_m_s: [0.5, -0.25, 3], issuer: 'a,b'}");
  ASSERT_TRUE(r.ok);
  ei::Value scratch;
  ASSERT_TRUE(ei::parse_field_path(reg(), ref, "v_B_m_s[1]", p, error));
  EXPECT_EQ(ei::field_cell(ei::select_field(r.value, p, scratch)), "-0.25");
  ASSERT_TRUE(ei::parse_field_path(reg(), ref, "issuer", p, error));
  EXPECT_EQ(ei::field_cell(ei::select_field(r.value, p, scratch)), "a,b");
  ASSERT_TRUE(ei::parse_field_path(reg(), ref, "v_B_m_s", p, error));
  EXPECT_EQ(ei::field_cell(ei::select_field(r.value, p, scratch)), "[0.5,-0.25,3]");

  // Octet sequences: an index past the sample's length is an empty cell, not an error.
  const std::string frame = "edgeflight::msg::StereoFrame";
  const auto f = ei::value_from_yaml(reg(), frame, "{left: [7, 8]}");
  ASSERT_TRUE(f.ok) << f.error;
  ASSERT_TRUE(ei::parse_field_path(reg(), frame, "left[1]", p, error)) << error;
  EXPECT_EQ(ei::field_cell(ei::select_field(f.value, p, scratch)), "8");
  ASSERT_TRUE(ei::parse_field_path(reg(), frame, "left[5]", p, error));
  EXPECT_EQ(ei::select_field(f.value, p, scratch), nullptr);
  EXPECT_EQ(ei::field_cell(nullptr), "");
}
