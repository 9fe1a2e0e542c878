#include "edgeflight/introspection/yaml_value.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <set>

namespace edgeflight::introspection {
namespace {

constexpr int kMaxDepth = 32;

bool is_byte_like(const TypeSpec& t) {
  return t.kind == TypeSpec::Kind::kPrimitive && (t.primitive == Primitive::kOctet || t.primitive == Primitive::kUInt8);
}

struct IntRange {
  std::int64_t lo;
  std::uint64_t hi;
};

IntRange range_of(Primitive p) {
  switch (p) {
    case Primitive::kOctet:
    case Primitive::kUInt8: return {0, 0xFF};
    case Primitive::kChar:
    case Primitive::kInt8: return {-128, 127};
    case Primitive::kInt16: return {-32768, 32767};
    case Primitive::kUInt16: return {0, 0xFFFF};
    case Primitive::kInt32: return {std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()};
    case Primitive::kUInt32: return {0, std::numeric_limits<std::uint32_t>::max()};
    case Primitive::kInt64: return {std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max()};
    default: return {0, std::numeric_limits<std::uint64_t>::max()};
  }
}

bool is_signed(Primitive p) {
  return p == Primitive::kChar || p == Primitive::kInt8 || p == Primitive::kInt16 || p == Primitive::kInt32 ||
         p == Primitive::kInt64;
}

// How the input looked, for error messages: quoted strings keep their quotes.
std::string shown(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Scalar:
      return n.Tag() == "!" ? "\"" + n.Scalar() + "\"" : n.Scalar().empty() ? std::string("nothing") : n.Scalar();
    default: return "nothing";
  }
}

bool plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

class Builder {
 public:
  explicit Builder(const TypeRegistry& reg) : reg_(reg) {}

  Value zero(const TypeSpec& t, int depth = 0) const {
    switch (t.kind) {
      case TypeSpec::Kind::kPrimitive: return zero_primitive(t.primitive);
      case TypeSpec::Kind::kString: return Value::make_string("");
      case TypeSpec::Kind::kEnum: {
        const EnumDef* e = reg_.find_enum(t.name);
        if (e == nullptr || e->enumerators.empty()) return Value::make_enum("", 0);
        return Value::make_enum(e->enumerators.front().first, e->enumerators.front().second);
      }
      case TypeSpec::Kind::kSequence:
        return is_byte_like(*t.element) ? Value::make_bytes({}) : Value::make_list({});
      case TypeSpec::Kind::kArray: return zero_array(t, 0, depth);
      case TypeSpec::Kind::kStruct: return zero_struct(t.name, depth);
    }
    return Value{};
  }

  Value zero_struct(const std::string& name, int depth) const {
    Value out = Value::make_struct();
    const StructDef* s = reg_.find_struct(name);
    if (s == nullptr || depth > kMaxDepth) return out;
    for (const auto& f : s->fields) out.add(f.name, zero(f.type, depth + 1));
    return out;
  }

  // Fills `out` (a struct of `name`) from mapping `n`.
  bool structure(const std::string& name, const YAML::Node& n, const std::string& path, Value& out,
                 std::vector<std::string>* given, int depth) {
    const StructDef* s = reg_.find_struct(name);
    if (s == nullptr) return fail(path, "unknown struct type '" + name + "'");
    if (depth > kMaxDepth) return fail(path, "type nesting too deep");
    if (!n.IsMap()) {
      if (n.IsNull()) {
        out = zero_struct(name, depth);
        return true;
      }
      return fail(path, "expected a mapping of " + name + "'s fields, got " + shown(n));
    }
    out = zero_struct(name, depth);
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) return fail(path, "field names must be plain words, got " + shown(kv.first));
      const std::string key = kv.first.Scalar();
      const std::string sub = path.empty() ? key : path + "." + key;
      std::size_t index = s->fields.size();
      for (std::size_t k = 0; k < s->fields.size(); ++k)
        if (s->fields[k].name == key) index = k;
      if (index == s->fields.size()) {
        std::string names;
        for (const auto& f : s->fields) names += (names.empty() ? "" : ", ") + f.name;
        return fail(sub, "unknown field of " + name + " (fields: " + names + ")");
      }
      if (!seen.insert(key).second) return fail(sub, "given twice");
      if (!value(s->fields[index].type, kv.second, sub, out.fields[index].second, depth + 1)) return false;
      if (given != nullptr) given->push_back(key);
    }
    return true;
  }

  const std::string& error() const { return error_; }

 private:
  static Value zero_primitive(Primitive p) {
    switch (p) {
      case Primitive::kBool: return Value::make_bool(false);
      case Primitive::kFloat32:
      case Primitive::kFloat64: return Value::make_float(0.0, p);
      default: return is_signed(p) ? Value::make_int(0, p) : Value::make_uint(0, p);
    }
  }

  Value zero_array(const TypeSpec& t, std::size_t dim, int depth) const {
    if (dim + 1 == t.dims.size() && is_byte_like(*t.element))
      return Value::make_bytes(std::vector<std::uint8_t>(t.dims[dim], 0));
    std::vector<Value> items;
    for (std::uint32_t k = 0; k < t.dims[dim]; ++k)
      items.push_back(dim + 1 == t.dims.size() ? zero(*t.element, depth + 1) : zero_array(t, dim + 1, depth + 1));
    return Value::make_list(std::move(items));
  }

  bool fail(const std::string& path, std::string what) {
    error_ = path.empty() ? std::move(what) : path + ": " + std::move(what);
    return false;
  }

  bool value(const TypeSpec& t, const YAML::Node& n, const std::string& path, Value& out, int depth) {
    if (depth > kMaxDepth) return fail(path, "type nesting too deep");
    switch (t.kind) {
      case TypeSpec::Kind::kPrimitive: return primitive(t.primitive, n, path, out);
      case TypeSpec::Kind::kString: {
        if (!n.IsScalar()) return fail(path, "expected a string, got " + shown(n));
        const std::string& s = n.Scalar();
        if (t.bound != 0 && s.size() > t.bound)
          return fail(path, "string of " + std::to_string(s.size()) + " characters is over its bound of " +
                                std::to_string(t.bound));
        out = Value::make_string(s);
        return true;
      }
      case TypeSpec::Kind::kEnum: return enumerator(t.name, n, path, out);
      case TypeSpec::Kind::kStruct: return structure(t.name, n, path, out, nullptr, depth);
      case TypeSpec::Kind::kSequence: {
        if (!n.IsSequence()) return fail(path, "expected a list, got " + shown(n));
        if (t.bound != 0 && n.size() > t.bound)
          return fail(path, "sequence of " + std::to_string(n.size()) + " elements is over its bound of " +
                                std::to_string(t.bound));
        return elements(*t.element, n, path, out, depth);
      }
      case TypeSpec::Kind::kArray: return array(t, 0, n, path, out, depth);
    }
    return fail(path, "unsupported type");
  }

  bool elements(const TypeSpec& element, const YAML::Node& n, const std::string& path, Value& out, int depth) {
    std::vector<Value> items(n.size());
    for (std::size_t k = 0; k < n.size(); ++k)
      if (!value(element, n[k], path + "[" + std::to_string(k) + "]", items[k], depth + 1)) return false;
    if (is_byte_like(element)) {
      std::vector<std::uint8_t> bytes;
      bytes.reserve(items.size());
      for (const auto& v : items) bytes.push_back(static_cast<std::uint8_t>(v.u));
      out = Value::make_bytes(std::move(bytes));
    } else {
      out = Value::make_list(std::move(items));
    }
    return true;
  }

  bool array(const TypeSpec& t, std::size_t dim, const YAML::Node& n, const std::string& path, Value& out, int depth) {
    if (!n.IsSequence()) return fail(path, "expected a list of " + std::to_string(t.dims[dim]) + ", got " + shown(n));
    if (n.size() != t.dims[dim])
      return fail(path, "array needs " + std::to_string(t.dims[dim]) + " elements, got " + std::to_string(n.size()));
    if (dim + 1 == t.dims.size()) return elements(*t.element, n, path, out, depth);
    std::vector<Value> items(n.size());
    for (std::size_t k = 0; k < n.size(); ++k)
      if (!array(t, dim + 1, n[k], path + "[" + std::to_string(k) + "]", items[k], depth + 1)) return false;
    out = Value::make_list(std::move(items));
    return true;
  }

  bool enumerator(const std::string& name, const YAML::Node& n, const std::string& path, Value& out) {
    const EnumDef* e = reg_.find_enum(name);
    if (e == nullptr) return fail(path, "unknown enum type '" + name + "'");
    if (!n.IsScalar()) return fail(path, "expected a name of " + name + ", got " + shown(n));
    const std::string& text = n.Scalar();
    if (const auto v = e->value_of(text)) {
      out = Value::make_enum(text, *v);
      return true;
    }
    std::uint32_t number = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), number);
    if (plain_scalar(n) && r.ec == std::errc() && r.ptr == text.data() + text.size())
      if (const std::string* known = e->name_of(number)) {
        out = Value::make_enum(*known, number);
        return true;
      }
    std::string names;
    for (const auto& [en, ev] : e->enumerators) names += (names.empty() ? "" : ", ") + en;
    return fail(path, "unknown " + name + " " + shown(n) + " (one of " + names + ")");
  }

  bool primitive(Primitive p, const YAML::Node& n, const std::string& path, Value& out) {
    const std::string& text = n.IsScalar() ? n.Scalar() : std::string();
    const char* first = text.data();
    const char* last = text.data() + text.size();
    if (p == Primitive::kBool) {
      if (plain_scalar(n) && (text == "true" || text == "True" || text == "TRUE")) out = Value::make_bool(true);
      else if (plain_scalar(n) && (text == "false" || text == "False" || text == "FALSE")) out = Value::make_bool(false);
      else return fail(path, "expected true or false, got " + shown(n));
      return true;
    }
    if (p == Primitive::kFloat32 || p == Primitive::kFloat64) {
      double d = 0;
      const char* start = first != last && *first == '+' ? first + 1 : first;
      const auto r = std::from_chars(start, last, d);
      // YAML spells the non-finite values .nan, .inf, -.inf
      const bool yaml_special = plain_scalar(n) && (text == ".nan" || text == ".NaN" || text == ".NAN" ||
                                                    text.ends_with(".inf") || text.ends_with(".Inf"));
      if (yaml_special) return fail(path, text + " is not a finite " + std::string(primitive_name(p)));
      if (!plain_scalar(n) || text.empty() || r.ec == std::errc::invalid_argument || r.ptr != last)
        return fail(path, "expected a number, got " + shown(n));
      if (r.ec == std::errc::result_out_of_range || !std::isfinite(d))
        return fail(path, text + " is not a finite " + std::string(primitive_name(p)));
      if (p == Primitive::kFloat32) {
        if (std::fabs(d) > std::numeric_limits<float>::max())
          return fail(path, text + " is out of range for float");
        d = static_cast<double>(static_cast<float>(d));
      }
      out = Value::make_float(d, p);
      return true;
    }
    // Integers; a char also takes a one-character string.
    if (p == Primitive::kChar && n.IsScalar() && n.Tag() == "!" && text.size() == 1) {
      out = Value::make_int(static_cast<signed char>(text[0]), p);
      return true;
    }
    const IntRange range = range_of(p);
    const std::string range_text = std::string(primitive_name(p)) + " (" + std::to_string(range.lo) + ".." +
                                   std::to_string(range.hi) + ")";
    const char* start = first != last && *first == '+' ? first + 1 : first;
    if (plain_scalar(n) && !text.empty() && *start == '-') {
      std::int64_t v = 0;
      const auto r = std::from_chars(start, last, v);
      if (r.ptr != last || r.ec == std::errc::invalid_argument)
        return fail(path, "expected an integer, got " + shown(n));
      if (r.ec == std::errc::result_out_of_range || v < range.lo)
        return fail(path, text + " is out of range for " + range_text);
      out = is_signed(p) ? Value::make_int(v, p) : Value::make_uint(static_cast<std::uint64_t>(v), p);
      return true;
    }
    std::uint64_t v = 0;
    const auto r = plain_scalar(n) && !text.empty() ? std::from_chars(start, last, v)
                                                    : std::from_chars_result{first, std::errc::invalid_argument};
    if (r.ptr != last || r.ec == std::errc::invalid_argument) return fail(path, "expected an integer, got " + shown(n));
    if (r.ec == std::errc::result_out_of_range || v > range.hi)
      return fail(path, text + " is out of range for " + range_text);
    out = is_signed(p) ? Value::make_int(static_cast<std::int64_t>(v), p) : Value::make_uint(v, p);
    return true;
  }

  const TypeRegistry& reg_;
  std::string error_;
};

}  // namespace

YamlValueResult value_from_yaml(const TypeRegistry& registry, std::string_view type_name, std::string_view text) {
  YamlValueResult r;
  const std::string name = TypeRegistry::normalize_name(type_name);
  if (registry.find_struct(name) == nullptr) {
    r.error = "unknown type '" + std::string(type_name) + "'";
    return r;
  }
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    r.error = "not valid YAML or JSON: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ", column " +
              std::to_string(e.mark.column + 1) + ")";
    return r;
  }
  Builder b(registry);
  try {
    if (!b.structure(name, root, "", r.value, &r.given, 0)) {
      r.error = b.error();
      r.value = Value{};
      r.given.clear();
      return r;
    }
  } catch (const YAML::Exception& e) {  // yaml-cpp throws on malformed trees; never seen, but never crash
    r.error = std::string("not valid YAML or JSON: ") + e.what();
    return r;
  }
  r.ok = true;
  return r;
}

Value zero_value(const TypeRegistry& registry, std::string_view type_name) {
  return Builder(registry).zero_struct(TypeRegistry::normalize_name(type_name), 0);
}

}  // namespace edgeflight::introspection
