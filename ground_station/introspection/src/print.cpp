#include "edgeflight/introspection/print.hpp"

#include <zlib.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace edgeflight::introspection {
namespace {

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

std::string hex_bytes(const std::vector<std::uint8_t>& b) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  s.reserve(b.size() * 2);
  for (auto x : b) {
    s += digits[x >> 4];
    s += digits[x & 15];
  }
  return s;
}

template <class T>
std::string shortest(T v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void json_string(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;  // bytes >= 0x80 pass through; IDL strings are meant to be UTF-8
        }
    }
  }
  out += '"';
}

bool is_scalar(const Value& v) {
  return v.kind != Value::Kind::kList && v.kind != Value::Kind::kStruct && v.kind != Value::Kind::kBytes;
}

std::string scalar_text(const Value& v) {
  switch (v.kind) {
    case Value::Kind::kBool: return v.b ? "true" : "false";
    case Value::Kind::kString: {
      std::string s;
      json_string(s, v.s);
      return s;
    }
    case Value::Kind::kEnum: return v.s.empty() ? std::to_string(v.u) : v.s;
    default: return format_number(v);
  }
}

std::string bytes_text(const Value& v, const TextOptions& o) {
  if (o.full || v.bytes.size() <= o.inline_bytes_max) {
    std::string s = "[";
    for (std::size_t k = 0; k < v.bytes.size(); ++k) s += std::string(k ? ", " : "") + std::to_string(v.bytes[k]);
    return s + "]";
  }
  return std::string("<") + std::to_string(v.bytes.size()) + " bytes, crc32 " + hex32(crc32(v.bytes)) + ">";
}

void text_value(std::string& out, const Value& v, const TextOptions& o, int level);

void text_member(std::string& out, const std::string& label, const Value& v, const TextOptions& o, int level) {
  const std::string pad(static_cast<std::size_t>(level * o.indent), ' ');
  out += pad + label + ":";
  if (is_scalar(v)) {
    out.append(" ").append(scalar_text(v)).append("\n");
  } else if (v.kind == Value::Kind::kBytes) {
    out.append(" ").append(bytes_text(v, o)).append("\n");
  } else if (v.kind == Value::Kind::kList) {
    bool all_scalar = true;
    for (const auto& item : v.items) all_scalar = all_scalar && is_scalar(item);
    if (all_scalar && v.items.size() <= 16) {
      out += " [";
      for (std::size_t k = 0; k < v.items.size(); ++k) out += std::string(k ? ", " : "") + scalar_text(v.items[k]);
      out += "]\n";
    } else {
      out += "\n";
      text_value(out, v, o, level + 1);
    }
  } else if (v.fields.empty()) {
    out += " {}\n";
  } else {
    out += "\n";
    text_value(out, v, o, level + 1);
  }
}

void text_value(std::string& out, const Value& v, const TextOptions& o, int level) {
  if (v.kind == Value::Kind::kStruct) {
    for (const auto& [n, f] : v.fields) text_member(out, n, f, o, level);
  } else if (v.kind == Value::Kind::kList) {
    for (std::size_t k = 0; k < v.items.size(); ++k) text_member(out, std::string("- [") + std::to_string(k) + "]", v.items[k], o, level);
  } else if (v.kind == Value::Kind::kBytes) {
    out += std::string(static_cast<std::size_t>(level * o.indent), ' ') + bytes_text(v, o) + "\n";
  } else {
    out += std::string(static_cast<std::size_t>(level * o.indent), ' ') + scalar_text(v) + "\n";
  }
}

void json_value(std::string& out, const Value& v) {
  switch (v.kind) {
    case Value::Kind::kBool: out += v.b ? "true" : "false"; return;
    case Value::Kind::kInt: out += std::to_string(v.i); return;
    case Value::Kind::kUInt: out += std::to_string(v.u); return;
    case Value::Kind::kFloat:
      // float32 values are printed as the exact double they widen to, so any JSON reader
      // that parses to double gets the very number a CDR reader produces.
      out += std::isfinite(v.f) ? shortest(v.f) : "null";
      return;
    case Value::Kind::kString: json_string(out, v.s); return;
    case Value::Kind::kEnum:
      if (v.s.empty()) out += std::to_string(v.u); else json_string(out, v.s);
      return;
    case Value::Kind::kBytes:
      out += '[';
      for (std::size_t k = 0; k < v.bytes.size(); ++k) {
        if (k) out += ',';
        out += std::to_string(v.bytes[k]);
      }
      out += ']';
      return;
    case Value::Kind::kList:
      out += '[';
      for (std::size_t k = 0; k < v.items.size(); ++k) {
        if (k) out += ',';
        json_value(out, v.items[k]);
      }
      out += ']';
      return;
    case Value::Kind::kStruct:
      out += '{';
      for (std::size_t k = 0; k < v.fields.size(); ++k) {
        if (k) out += ',';
        json_string(out, v.fields[k].first);
        out += ':';
        json_value(out, v.fields[k].second);
      }
      out += '}';
      return;
  }
}

bool is_octet_array(const TypeSpec& t);

void columns_of(const TypeRegistry& reg, const TypeSpec& t, const std::string& prefix, std::vector<std::string>& out,
                int depth) {
  if (depth > 32) return;
  if (t.kind == TypeSpec::Kind::kStruct) {
    if (const StructDef* s = reg.find_struct(t.name))
      for (const auto& f : s->fields) columns_of(reg, f.type, prefix.empty() ? f.name : prefix + "." + f.name, out, depth + 1);
    return;
  }
  if (t.kind == TypeSpec::Kind::kArray) {
    // Octet arrays stay one hex column like octet sequences.
    const TypeSpec& e = *t.element;
    if (is_octet_array(t)) {
      out.push_back(prefix);
      return;
    }
    TypeSpec inner = t;
    inner.dims.erase(inner.dims.begin());
    for (std::uint32_t k = 0; k < t.dims[0]; ++k)
      columns_of(reg, inner.dims.empty() ? e : inner, prefix + "." + std::to_string(k), out, depth + 1);
    return;
  }
  out.push_back(prefix);
}

bool is_octet_array(const TypeSpec& t) {
  return t.kind == TypeSpec::Kind::kArray && t.dims.size() == 1 && t.element->kind == TypeSpec::Kind::kPrimitive &&
         (t.element->primitive == Primitive::kOctet || t.element->primitive == Primitive::kUInt8);
}

// Walks type and value together so every row has exactly the csv_columns cells, whatever the data.
void cells_of(const TypeRegistry& reg, const TypeSpec& t, const Value* v, std::vector<std::string>& out, int depth) {
  if (depth > 32) return;
  if (t.kind == TypeSpec::Kind::kStruct) {
    const StructDef* s = reg.find_struct(t.name);
    if (s == nullptr) return;
    for (const auto& f : s->fields) {
      const Value* fv = nullptr;
      if (v != nullptr && v->kind == Value::Kind::kStruct)
        for (const auto& [n, x] : v->fields)
          if (n == f.name) fv = &x;
      cells_of(reg, f.type, fv, out, depth + 1);
    }
    return;
  }
  if (t.kind == TypeSpec::Kind::kArray && !is_octet_array(t)) {
    TypeSpec inner = t;
    inner.dims.erase(inner.dims.begin());
    const TypeSpec& sub = inner.dims.empty() ? *t.element : inner;
    for (std::uint32_t k = 0; k < t.dims[0]; ++k) {
      const Value* item = v != nullptr && v->kind == Value::Kind::kList && k < v->items.size() ? &v->items[k] : nullptr;
      if (item == nullptr && v != nullptr && v->kind == Value::Kind::kBytes && k < v->bytes.size()) {
        out.push_back(std::to_string(v->bytes[k]));
        continue;
      }
      cells_of(reg, sub, item, out, depth + 1);
    }
    return;
  }
  if (v == nullptr) {
    out.emplace_back();
  } else if (v->kind == Value::Kind::kBytes) {
    out.push_back(hex_bytes(v->bytes));
  } else if (v->kind == Value::Kind::kString) {
    out.push_back(v->s);
  } else if (v->kind == Value::Kind::kList || v->kind == Value::Kind::kStruct) {
    std::string j;
    json_value(j, *v);
    out.push_back(std::move(j));
  } else {
    out.push_back(scalar_text(*v));
  }
}

}  // namespace

std::string json_quote(std::string_view s) {
  std::string out;
  json_string(out, s);
  return out;
}

std::uint32_t crc32(std::span<const std::uint8_t> data) {
  // crc32_z takes a size_t length: no 4 GiB limit to split around.
  return static_cast<std::uint32_t>(::crc32_z(0L, data.data(), data.size()));
}

std::string format_number(const Value& v) {
  switch (v.kind) {
    case Value::Kind::kInt: return std::to_string(v.i);
    case Value::Kind::kUInt:
    case Value::Kind::kEnum: return std::to_string(v.u);
    case Value::Kind::kBool: return v.b ? "1" : "0";
    case Value::Kind::kFloat:
      if (std::isnan(v.f)) return "nan";
      if (std::isinf(v.f)) return v.f > 0 ? "inf" : "-inf";
      return v.primitive == Primitive::kFloat32 ? shortest(static_cast<float>(v.f)) : shortest(v.f);
    default: return "";
  }
}

std::string to_text(const Value& value, const TextOptions& options) {
  std::string out;
  text_value(out, value, options, 0);
  return out;
}

std::string to_json(const Value& value) {
  std::string out;
  json_value(out, value);
  return out;
}

std::vector<std::string> csv_columns(const TypeRegistry& registry, std::string_view type_name) {
  std::vector<std::string> out;
  TypeSpec t;
  t.kind = TypeSpec::Kind::kStruct;
  t.name = TypeRegistry::normalize_name(type_name);
  if (registry.find_struct(t.name) == nullptr) return out;
  columns_of(registry, t, "", out, 0);
  return out;
}

std::vector<std::string> csv_cells(const TypeRegistry& registry, std::string_view type_name, const Value& value) {
  std::vector<std::string> out;
  TypeSpec t;
  t.kind = TypeSpec::Kind::kStruct;
  t.name = TypeRegistry::normalize_name(type_name);
  cells_of(registry, t, &value, out, 0);
  return out;
}

std::string csv_line(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (k) out += ',';
    const std::string& c = cells[k];
    if (c.find_first_of(",\"\r\n") == std::string::npos) {
      out += c;
    } else {
      out += '"';
      for (char ch : c) {
        if (ch == '"') out += '"';
        out += ch;
      }
      out += '"';
    }
  }
  return out;
}

}  // namespace edgeflight::introspection
