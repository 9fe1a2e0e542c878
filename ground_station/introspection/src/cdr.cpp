#include "edgeflight/introspection/cdr.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace edgeflight::introspection {
namespace {

constexpr std::size_t kHeaderSize = 4;
constexpr int kMaxDepth = 32;  // IDL without recursion is shallow; guards against hostile registries

// Smallest number of payload bytes one element of `t` can occupy, so a claimed sequence
// length can be checked against what is left before anything is allocated.
std::size_t min_size(const TypeRegistry& reg, const TypeSpec& t, int depth = 0) {
  if (depth > kMaxDepth) return 1;
  switch (t.kind) {
    case TypeSpec::Kind::kPrimitive: return primitive_size(t.primitive);
    case TypeSpec::Kind::kString:
    case TypeSpec::Kind::kSequence:
    case TypeSpec::Kind::kEnum: return 4;
    case TypeSpec::Kind::kArray: {
      std::size_t n = min_size(reg, *t.element, depth + 1);
      for (auto d : t.dims) n *= d;
      return n;
    }
    case TypeSpec::Kind::kStruct: {
      std::size_t n = 0;
      if (const StructDef* s = reg.find_struct(t.name))
        for (const auto& f : s->fields) n += min_size(reg, f.type, depth + 1);
      return n;
    }
  }
  return 1;
}

bool is_byte_like(const TypeSpec& t) {
  return t.kind == TypeSpec::Kind::kPrimitive &&
         (t.primitive == Primitive::kOctet || t.primitive == Primitive::kUInt8);
}

class Decoder {
 public:
  Decoder(const TypeRegistry& reg, std::span<const std::uint8_t> data, bool little)
      : reg_(reg), data_(data), little_(little) {}

  bool value(const TypeSpec& t, Value& out, int depth) {
    if (depth > kMaxDepth) return fail("type nesting too deep");
    switch (t.kind) {
      case TypeSpec::Kind::kPrimitive: return primitive(t.primitive, out);
      case TypeSpec::Kind::kString: return string(t.bound, out);
      case TypeSpec::Kind::kEnum: {
        std::uint32_t v = 0;
        if (!scalar(v)) return false;
        const EnumDef* e = reg_.find_enum(t.name);
        const std::string* name = e != nullptr ? e->name_of(v) : nullptr;
        out = Value::make_enum(name != nullptr ? *name : std::string(), v);
        return true;
      }
      case TypeSpec::Kind::kStruct: return structure(t.name, out, depth);
      case TypeSpec::Kind::kSequence: {
        std::uint32_t n = 0;
        if (!scalar(n)) return false;
        if (t.bound != 0 && n > t.bound)
          return fail("sequence length " + std::to_string(n) + " exceeds bound " + std::to_string(t.bound));
        return elements(*t.element, n, out, depth);
      }
      case TypeSpec::Kind::kArray: return array(t, 0, out, depth);
    }
    return fail("unknown type kind");
  }

  bool structure(const std::string& name, Value& out, int depth) {
    const StructDef* s = reg_.find_struct(name);
    if (s == nullptr) return fail("unknown struct type '" + name + "'");
    out = Value::make_struct();
    out.fields.reserve(s->fields.size());
    for (const auto& f : s->fields) {
      Value v;
      if (!value(f.type, v, depth + 1)) {
        error_ = f.name + ": " + error_;
        return false;
      }
      out.fields.emplace_back(f.name, std::move(v));
    }
    return true;
  }

  const std::string& error() const { return error_; }
  std::size_t position() const { return pos_; }

 private:
  bool fail(std::string what) {
    error_ = std::move(what);
    return false;
  }

  bool align(std::size_t n) {
    const std::size_t rel = pos_ - kHeaderSize;
    const std::size_t pad = (n - rel % n) % n;
    if (pad > data_.size() - pos_) return truncated();
    pos_ += pad;
    return true;
  }
  bool truncated() {
    return fail("truncated payload at byte " + std::to_string(pos_) + " of " + std::to_string(data_.size()));
  }

  template <class T>
  bool scalar(T& v) {
    if (!align(sizeof(T))) return false;
    if (sizeof(T) > data_.size() - pos_) return truncated();
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, data_.data() + pos_, sizeof(T));
    if (little_ != (std::endian::native == std::endian::little))
      for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(raw[k], raw[sizeof(T) - 1 - k]);
    std::memcpy(&v, raw, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }

  bool primitive(Primitive p, Value& out) {
    switch (p) {
      case Primitive::kBool: {
        std::uint8_t v = 0;
        if (!scalar(v)) return false;
        if (v > 1) return fail("boolean byte " + std::to_string(v) + " is neither 0 nor 1");
        out = Value::make_bool(v != 0);
        return true;
      }
      case Primitive::kOctet:
      case Primitive::kUInt8: { std::uint8_t v = 0; if (!scalar(v)) return false; out = Value::make_uint(v, p); return true; }
      case Primitive::kChar:
      case Primitive::kInt8: { std::int8_t v = 0; if (!scalar(v)) return false; out = Value::make_int(v, p); return true; }
      case Primitive::kInt16: { std::int16_t v = 0; if (!scalar(v)) return false; out = Value::make_int(v, p); return true; }
      case Primitive::kUInt16: { std::uint16_t v = 0; if (!scalar(v)) return false; out = Value::make_uint(v, p); return true; }
      case Primitive::kInt32: { std::int32_t v = 0; if (!scalar(v)) return false; out = Value::make_int(v, p); return true; }
      case Primitive::kUInt32: { std::uint32_t v = 0; if (!scalar(v)) return false; out = Value::make_uint(v, p); return true; }
      case Primitive::kInt64: { std::int64_t v = 0; if (!scalar(v)) return false; out = Value::make_int(v, p); return true; }
      case Primitive::kUInt64: { std::uint64_t v = 0; if (!scalar(v)) return false; out = Value::make_uint(v, p); return true; }
      case Primitive::kFloat32: { float v = 0; if (!scalar(v)) return false; out = Value::make_float(v, p); return true; }
      case Primitive::kFloat64: { double v = 0; if (!scalar(v)) return false; out = Value::make_float(v, p); return true; }
    }
    return fail("unknown primitive");
  }

  bool string(std::uint32_t bound, Value& out) {
    std::uint32_t n = 0;
    if (!scalar(n)) return false;
    if (n > data_.size() - pos_) return truncated();
    std::size_t len = n;
    // fastcdr writes strlen + 1 including the terminating NUL
    if (len > 0 && data_[pos_ + len - 1] == 0) --len;
    if (bound != 0 && len > bound)
      return fail("string length " + std::to_string(len) + " exceeds bound " + std::to_string(bound));
    out = Value::make_string(std::string(reinterpret_cast<const char*>(data_.data() + pos_), len));
    pos_ += n;
    return true;
  }

  bool elements(const TypeSpec& element, std::size_t n, Value& out, int depth) {
    const std::size_t each = std::max<std::size_t>(1, min_size(reg_, element));
    if (n > (data_.size() - pos_) / each + 1) return truncated();
    if (is_byte_like(element)) {
      if (n > data_.size() - pos_) return truncated();
      out = Value::make_bytes(std::vector<std::uint8_t>(data_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                                        data_.begin() + static_cast<std::ptrdiff_t>(pos_ + n)));
      pos_ += n;
      return true;
    }
    out = Value::make_list({});
    out.items.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
      Value v;
      if (!value(element, v, depth + 1)) {
        error_ = std::string("[") + std::to_string(k) + "]: " + error_;
        return false;
      }
      out.items.push_back(std::move(v));
    }
    return true;
  }

  bool array(const TypeSpec& t, std::size_t dim, Value& out, int depth) {
    if (dim + 1 == t.dims.size()) return elements(*t.element, t.dims[dim], out, depth);
    out = Value::make_list({});
    for (std::uint32_t k = 0; k < t.dims[dim]; ++k) {
      Value v;
      if (!array(t, dim + 1, v, depth + 1)) return false;
      out.items.push_back(std::move(v));
    }
    return true;
  }

  const TypeRegistry& reg_;
  std::span<const std::uint8_t> data_;
  bool little_;
  std::size_t pos_ = kHeaderSize;
  std::string error_;
};

class Encoder {
 public:
  Encoder(const TypeRegistry& reg, std::vector<std::uint8_t>& out, bool little)
      : reg_(reg), out_(out), little_(little) {}

  bool value(const TypeSpec& t, const Value& v, int depth) {
    if (depth > kMaxDepth) return fail("type nesting too deep");
    switch (t.kind) {
      case TypeSpec::Kind::kPrimitive: return primitive(t.primitive, v);
      case TypeSpec::Kind::kString: {
        if (v.kind != Value::Kind::kString) return fail("expected a string");
        if (t.bound != 0 && v.s.size() > t.bound) return fail("string longer than bound " + std::to_string(t.bound));
        if (v.s.size() >= std::numeric_limits<std::uint32_t>::max()) return fail("string too long");
        scalar(static_cast<std::uint32_t>(v.s.size() + 1));
        out_.insert(out_.end(), v.s.begin(), v.s.end());
        out_.push_back(0);
        return true;
      }
      case TypeSpec::Kind::kEnum: {
        const EnumDef* e = reg_.find_enum(t.name);
        if (e == nullptr) return fail("unknown enum '" + t.name + "'");
        std::uint64_t n = 0;
        if (v.kind == Value::Kind::kEnum && !v.s.empty()) {
          const auto found = e->value_of(v.s);
          if (!found) return fail("'" + v.s + "' is not an enumerator of " + t.name);
          n = *found;
        } else if (!as_uint(v, n, 0xFFFFFFFFu)) {
          return false;
        }
        scalar(static_cast<std::uint32_t>(n));
        return true;
      }
      case TypeSpec::Kind::kStruct: return structure(t.name, v, depth);
      case TypeSpec::Kind::kSequence: {
        const std::size_t n = count(v);
        if (t.bound != 0 && n > t.bound) return fail("sequence longer than bound " + std::to_string(t.bound));
        scalar(static_cast<std::uint32_t>(n));
        return elements(*t.element, v, depth);
      }
      case TypeSpec::Kind::kArray: return array(t, 0, v, depth);
    }
    return fail("unknown type kind");
  }

  bool structure(const std::string& name, const Value& v, int depth) {
    const StructDef* s = reg_.find_struct(name);
    if (s == nullptr) return fail("unknown struct type '" + name + "'");
    if (v.kind != Value::Kind::kStruct) return fail("expected a struct for " + name);
    for (const auto& f : s->fields) {
      const Value* fv = nullptr;
      for (const auto& [n, x] : v.fields)
        if (n == f.name) fv = &x;
      if (fv == nullptr) return fail("missing field '" + f.name + "'");
      if (!value(f.type, *fv, depth + 1)) {
        error_ = f.name + ": " + error_;
        return false;
      }
    }
    return true;
  }

  const std::string& error() const { return error_; }

 private:
  bool fail(std::string what) {
    error_ = std::move(what);
    return false;
  }
  void align(std::size_t n) {
    const std::size_t rel = out_.size() - kHeaderSize;
    out_.resize(out_.size() + (n - rel % n) % n, 0);
  }
  template <class T>
  void scalar(T v) {
    align(sizeof(T));
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    if (little_ != (std::endian::native == std::endian::little))
      for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(raw[k], raw[sizeof(T) - 1 - k]);
    out_.insert(out_.end(), raw, raw + sizeof(T));
  }

  bool as_int(const Value& v, std::int64_t& out, std::int64_t lo, std::int64_t hi) {
    if (v.kind == Value::Kind::kInt) {
      out = v.i;
    } else if (v.kind == Value::Kind::kUInt || v.kind == Value::Kind::kEnum) {
      if (v.u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return fail("integer out of range");
      out = static_cast<std::int64_t>(v.u);
    } else if (v.kind == Value::Kind::kBool) {
      out = v.b ? 1 : 0;
    } else {
      return fail("expected an integer");
    }
    if (out < lo || out > hi) return fail("integer " + std::to_string(out) + " out of range");
    return true;
  }
  bool as_uint(const Value& v, std::uint64_t& out, std::uint64_t hi) {
    if (v.kind == Value::Kind::kUInt || v.kind == Value::Kind::kEnum) {
      out = v.u;
    } else if (v.kind == Value::Kind::kInt) {
      if (v.i < 0) return fail("negative value for an unsigned field");
      out = static_cast<std::uint64_t>(v.i);
    } else if (v.kind == Value::Kind::kBool) {
      out = v.b ? 1 : 0;
    } else {
      return fail("expected an unsigned integer");
    }
    if (out > hi) return fail("integer " + std::to_string(out) + " out of range");
    return true;
  }

  bool primitive(Primitive p, const Value& v) {
    std::int64_t i = 0;
    std::uint64_t u = 0;
    switch (p) {
      case Primitive::kBool:
        if (v.kind != Value::Kind::kBool) return fail("expected a boolean");
        scalar(static_cast<std::uint8_t>(v.b ? 1 : 0));
        return true;
      case Primitive::kOctet:
      case Primitive::kUInt8: if (!as_uint(v, u, 0xFF)) return false; scalar(static_cast<std::uint8_t>(u)); return true;
      case Primitive::kChar:
      case Primitive::kInt8: if (!as_int(v, i, -128, 127)) return false; scalar(static_cast<std::int8_t>(i)); return true;
      case Primitive::kInt16: if (!as_int(v, i, -32768, 32767)) return false; scalar(static_cast<std::int16_t>(i)); return true;
      case Primitive::kUInt16: if (!as_uint(v, u, 0xFFFF)) return false; scalar(static_cast<std::uint16_t>(u)); return true;
      case Primitive::kInt32:
        if (!as_int(v, i, std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max())) return false;
        scalar(static_cast<std::int32_t>(i));
        return true;
      case Primitive::kUInt32: if (!as_uint(v, u, 0xFFFFFFFFu)) return false; scalar(static_cast<std::uint32_t>(u)); return true;
      case Primitive::kInt64:
        if (!as_int(v, i, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max())) return false;
        scalar(i);
        return true;
      case Primitive::kUInt64: if (!as_uint(v, u, std::numeric_limits<std::uint64_t>::max())) return false; scalar(u); return true;
      case Primitive::kFloat32:
      case Primitive::kFloat64: {
        double d = 0;
        if (v.kind == Value::Kind::kFloat) d = v.f;
        else if (v.kind == Value::Kind::kInt) d = static_cast<double>(v.i);
        else if (v.kind == Value::Kind::kUInt) d = static_cast<double>(v.u);
        else return fail("expected a number");
        if (p == Primitive::kFloat32) scalar(static_cast<float>(d)); else scalar(d);
        return true;
      }
    }
    return fail("unknown primitive");
  }

  static std::size_t count(const Value& v) {
    return v.kind == Value::Kind::kBytes ? v.bytes.size() : v.kind == Value::Kind::kList ? v.items.size() : 0;
  }

  bool elements(const TypeSpec& element, const Value& v, int depth) {
    if (v.kind == Value::Kind::kBytes) {
      if (!is_byte_like(element)) return fail("bytes given for a non-octet sequence");
      out_.insert(out_.end(), v.bytes.begin(), v.bytes.end());
      return true;
    }
    if (v.kind != Value::Kind::kList) return fail("expected a list");
    for (std::size_t k = 0; k < v.items.size(); ++k)
      if (!value(element, v.items[k], depth + 1)) {
        error_ = std::string("[") + std::to_string(k) + "]: " + error_;
        return false;
      }
    return true;
  }

  bool array(const TypeSpec& t, std::size_t dim, const Value& v, int depth) {
    if (count(v) != t.dims[dim])
      return fail("array needs " + std::to_string(t.dims[dim]) + " elements, got " + std::to_string(count(v)));
    if (dim + 1 == t.dims.size()) return elements(*t.element, v, depth);
    if (v.kind != Value::Kind::kList) return fail("expected a list");
    for (const auto& item : v.items)
      if (!array(t, dim + 1, item, depth + 1)) return false;
    return true;
  }

  const TypeRegistry& reg_;
  std::vector<std::uint8_t>& out_;
  bool little_;
  std::string error_;
};

}  // namespace

DecodeResult decode_cdr(const TypeRegistry& registry, std::string_view type_name,
                        std::span<const std::uint8_t> payload) {
  DecodeResult r;
  const std::string name = TypeRegistry::normalize_name(type_name);
  if (registry.find_struct(name) == nullptr) {
    r.error = "unknown type '" + std::string(type_name) + "'";
    return r;
  }
  if (payload.size() < kHeaderSize) {
    r.error = "payload of " + std::to_string(payload.size()) + " bytes has no encapsulation header";
    return r;
  }
  // Encapsulation ids: 0x0000 CDR_BE, 0x0001 CDR_LE (PL_CDR and XCDR2 are other layouts)
  if (payload[0] != 0 || payload[1] > 1) {
    r.error = "unsupported encapsulation 0x" + [&] {
      static const char* hex = "0123456789abcdef";
      std::string s;
      for (int k = 0; k < 2; ++k) {
        s += hex[payload[k] >> 4];
        s += hex[payload[k] & 15];
      }
      return s;
    }() + " (only plain CDR v1)";
    return r;
  }
  Decoder d(registry, payload, payload[1] == 1);
  if (!d.structure(name, r.value, 0)) {
    r.error = d.error();
    r.value = Value{};
    return r;
  }
  r.consumed = d.position();
  r.ok = true;
  return r;
}

bool encode_cdr(const TypeRegistry& registry, std::string_view type_name, const Value& value,
                std::vector<std::uint8_t>& out, std::string& error, Endian endian) {
  out.clear();
  const bool little = endian == Endian::kLittle;
  out.insert(out.end(), {0x00, static_cast<std::uint8_t>(little ? 1 : 0), 0x00, 0x00});
  Encoder e(registry, out, little);
  if (!e.structure(TypeRegistry::normalize_name(type_name), value, 0)) {
    error = e.error();
    out.clear();
    return false;
  }
  return true;
}

}  // namespace edgeflight::introspection
