#pragma once
// Dynamic value tree produced by the CDR decoder and consumed by the printers and the encoder.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "edgeflight/introspection/type_model.hpp"

namespace edgeflight::introspection {

struct Value {
  enum class Kind : std::uint8_t { kBool, kInt, kUInt, kFloat, kString, kEnum, kBytes, kList, kStruct };
  Kind kind = Kind::kStruct;
  Primitive primitive = Primitive::kOctet;  // scalar kinds: the IDL primitive it came from
  bool b = false;
  std::int64_t i = 0;
  std::uint64_t u = 0;    // kUInt; kEnum: numeric value
  double f = 0.0;         // kFloat (float32 stored exactly as double)
  std::string s;          // kString; kEnum: enumerator name ("" when unknown value)
  std::vector<std::uint8_t> bytes;                      // kBytes: octet/uint8 sequences and arrays
  std::vector<Value> items;                             // kList
  std::vector<std::pair<std::string, Value>> fields;    // kStruct, in declaration order

  // nullptr when absent / not a struct. Path uses dots: "a.b.0".
  const Value* find(std::string_view path) const;

  static Value make_bool(bool v);
  static Value make_int(std::int64_t v, Primitive p = Primitive::kInt64);
  static Value make_uint(std::uint64_t v, Primitive p = Primitive::kUInt64);
  static Value make_float(double v, Primitive p = Primitive::kFloat64);
  static Value make_string(std::string v);
  static Value make_enum(std::string name, std::uint32_t value);
  static Value make_bytes(std::vector<std::uint8_t> v);
  static Value make_list(std::vector<Value> v);
  static Value make_struct();
  Value& add(std::string name, Value v);  // struct field, returns the stored value
};

bool operator==(const Value& a, const Value& b);

}  // namespace edgeflight::introspection
