#include "edgeflight/introspection/value.hpp"

#include <charconv>
#include <cmath>

namespace edgeflight::introspection {

namespace {
Value scalar(Value::Kind kind, Primitive p) {
  Value out;
  out.kind = kind;
  out.primitive = p;
  return out;
}
}  // namespace

Value Value::make_bool(bool v) {
  Value out = scalar(Kind::kBool, Primitive::kBool);
  out.b = v;
  return out;
}
Value Value::make_int(std::int64_t v, Primitive p) {
  Value out = scalar(Kind::kInt, p);
  out.i = v;
  return out;
}
Value Value::make_uint(std::uint64_t v, Primitive p) {
  Value out = scalar(Kind::kUInt, p);
  out.u = v;
  return out;
}
Value Value::make_float(double v, Primitive p) {
  Value out = scalar(Kind::kFloat, p);
  out.f = v;
  return out;
}
Value Value::make_string(std::string v) {
  Value out = scalar(Kind::kString, Primitive::kChar);
  out.s = std::move(v);
  return out;
}
Value Value::make_enum(std::string name, std::uint32_t value) {
  Value out = scalar(Kind::kEnum, Primitive::kUInt32);
  out.s = std::move(name);
  out.u = value;
  return out;
}
Value Value::make_bytes(std::vector<std::uint8_t> v) {
  Value out = scalar(Kind::kBytes, Primitive::kOctet);
  out.bytes = std::move(v);
  return out;
}
Value Value::make_list(std::vector<Value> v) {
  Value out = scalar(Kind::kList, Primitive::kOctet);
  out.items = std::move(v);
  return out;
}
Value Value::make_struct() { return Value{}; }

Value& Value::add(std::string name, Value v) {
  fields.emplace_back(std::move(name), std::move(v));
  return fields.back().second;
}

const Value* Value::find(std::string_view path) const {
  const Value* cur = this;
  while (!path.empty() && cur != nullptr) {
    const auto dot = path.find('.');
    const std::string_view head = path.substr(0, dot);
    path = dot == std::string_view::npos ? std::string_view{} : path.substr(dot + 1);
    const Value* next = nullptr;
    if (cur->kind == Kind::kStruct) {
      for (const auto& [n, v] : cur->fields)
        if (n == head) next = &v;
    } else if (cur->kind == Kind::kList) {
      std::size_t index = 0;
      const auto r = std::from_chars(head.data(), head.data() + head.size(), index);
      if (r.ec == std::errc() && r.ptr == head.data() + head.size() && index < cur->items.size())
        next = &cur->items[index];
    }
    cur = next;
  }
  return cur;
}

bool operator==(const Value& a, const Value& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case Value::Kind::kBool: return a.b == b.b;
    case Value::Kind::kInt: return a.i == b.i;
    case Value::Kind::kUInt: return a.u == b.u;
    case Value::Kind::kFloat: return a.f == b.f || (std::isnan(a.f) && std::isnan(b.f));
    case Value::Kind::kString: return a.s == b.s;
    case Value::Kind::kEnum: return a.u == b.u;
    case Value::Kind::kBytes: return a.bytes == b.bytes;
    case Value::Kind::kList: return a.items == b.items;
    case Value::Kind::kStruct: return a.fields == b.fields;
  }
  return false;
}

}  // namespace edgeflight::introspection
