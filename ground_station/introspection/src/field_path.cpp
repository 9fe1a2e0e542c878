#include "edgeflight/introspection/field_path.hpp"

#include <charconv>

#include "edgeflight/introspection/print.hpp"

namespace edgeflight::introspection {
namespace {

bool parse_index(std::string_view s, std::size_t& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// "a.b[3][1].c" -> a, b, 3, 1, c
bool split(std::string_view text, std::vector<std::string>& steps, std::string& problem) {
  std::size_t i = 0;
  bool expect_name = true;
  while (i < text.size()) {
    if (text[i] == '[') {
      const auto close = text.find(']', i);
      if (close == std::string_view::npos) return (problem = "'[' without ']'", false);
      std::size_t index = 0;
      if (!parse_index(text.substr(i + 1, close - i - 1), index))
        return (problem = "index '" + std::string(text.substr(i + 1, close - i - 1)) + "' is not a number", false);
      steps.push_back(std::to_string(index));
      i = close + 1;
      expect_name = false;
      continue;
    }
    if (text[i] == '.') {
      if (expect_name) return (problem = "empty field name", false);
      ++i;
      expect_name = true;
      continue;
    }
    if (!expect_name) return (problem = "expected '.' or '[' after ']'", false);
    const auto end = text.find_first_of(".[", i);
    steps.emplace_back(text.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i));
    i = end == std::string_view::npos ? text.size() : end;
    expect_name = false;
  }
  if (expect_name) return (problem = "empty field name", false);
  return true;
}

}  // namespace

bool parse_field_path(const TypeRegistry& registry, std::string_view type_name, std::string_view text,
                      FieldPath& out, std::string& error) {
  out = FieldPath{std::string(text), {}};
  std::string problem;
  auto fail = [&](const std::string& what) {
    error = "field '" + std::string(text) + "': " + what;
    return false;
  };
  if (!split(text, out.steps, problem)) return fail(problem);
  TypeSpec t;
  t.kind = TypeSpec::Kind::kStruct;
  t.name = TypeRegistry::normalize_name(type_name);
  std::size_t array_dim = 0;  // dimensions of `t` already indexed (multi-dimensional arrays)
  std::string where = t.name;
  for (const auto& step : out.steps) {
    std::size_t index = 0;
    const bool is_index = parse_index(step, index);
    if (t.kind == TypeSpec::Kind::kStruct) {
      const StructDef* s = registry.find_struct(t.name);
      if (s == nullptr) return fail("unknown type '" + t.name + "'");
      const Field* f = nullptr;
      for (const auto& x : s->fields)
        if (x.name == step) f = &x;
      if (f == nullptr) {
        std::string names;
        for (const auto& x : s->fields) names += (names.empty() ? "" : ", ") + x.name;
        return fail(t.name + " has no field '" + step + "' (fields: " + names + ")");
      }
      t = f->type;
      array_dim = 0;
      where = step;
    } else if (t.kind == TypeSpec::Kind::kArray && is_index) {
      if (index >= t.dims[array_dim])
        return fail("index " + step + " past the end of " + where + " (" + std::to_string(t.dims[array_dim]) +
                    " elements)");
      if (++array_dim == t.dims.size()) {
        const TypeSpec element = *t.element;
        t = element;
        array_dim = 0;
      }
    } else if (t.kind == TypeSpec::Kind::kSequence && is_index) {
      const TypeSpec element = *t.element;
      t = element;
    } else {
      return fail(where + " has no " + (is_index ? "index " : "field ") + "'" + step + "'");
    }
  }
  return true;
}

const Value* select_field(const Value& root, const FieldPath& path, Value& scratch) {
  const Value* cur = &root;
  for (const auto& step : path.steps) {
    if (cur == nullptr) return nullptr;
    std::size_t index = 0;
    if (cur->kind == Value::Kind::kStruct) {
      const Value* next = nullptr;
      for (const auto& [n, v] : cur->fields)
        if (n == step) next = &v;
      cur = next;
    } else if (cur->kind == Value::Kind::kList && parse_index(step, index)) {
      cur = index < cur->items.size() ? &cur->items[index] : nullptr;
    } else if (cur->kind == Value::Kind::kBytes && parse_index(step, index)) {
      if (index >= cur->bytes.size()) return nullptr;
      scratch = Value::make_uint(cur->bytes[index], Primitive::kOctet);
      cur = &scratch;
    } else {
      return nullptr;
    }
  }
  return cur;
}

std::string field_cell(const Value* v) {
  if (v == nullptr) return "";
  switch (v->kind) {
    case Value::Kind::kBool: return v->b ? "true" : "false";
    case Value::Kind::kString: return v->s;
    case Value::Kind::kEnum: return v->s.empty() ? std::to_string(v->u) : v->s;
    case Value::Kind::kBytes:
    case Value::Kind::kList:
    case Value::Kind::kStruct: return to_json(*v);
    default: return format_number(*v);
  }
}

}  // namespace edgeflight::introspection
