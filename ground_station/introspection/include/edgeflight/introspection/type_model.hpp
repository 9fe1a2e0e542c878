#pragma once
// Type model of the OMG IDL subset EdgeFlight topics use, and the registry that parses
// IDL texts into it. Tools (efctl echo/export/record) look types up by the fully scoped
// name DDS announces (e.g. "edgeflight::msg::StereoFrame") and decode raw CDR with it.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace edgeflight::introspection {

enum class Primitive : std::uint8_t {
  kBool, kOctet, kChar, kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kInt64, kUInt64,
  kFloat32, kFloat64
};

// Size in bytes of one serialized primitive (also its CDR alignment).
std::size_t primitive_size(Primitive p);
std::string_view primitive_name(Primitive p);

struct TypeSpec {
  enum class Kind : std::uint8_t { kPrimitive, kString, kSequence, kArray, kStruct, kEnum };
  Kind kind = Kind::kPrimitive;
  Primitive primitive = Primitive::kOctet;       // kPrimitive
  std::uint32_t bound = 0;                       // kString, kSequence: 0 = unbounded
  std::vector<std::uint32_t> dims;               // kArray: outermost first
  std::shared_ptr<const TypeSpec> element;       // kSequence, kArray
  std::string name;                              // kStruct, kEnum: fully scoped name
};

struct Field {
  std::string name;
  TypeSpec type;
};

struct StructDef {
  std::string scoped_name;
  std::vector<Field> fields;
  std::string file;  // IDL file stem that defines it
};

struct EnumDef {
  std::string scoped_name;
  std::vector<std::pair<std::string, std::uint32_t>> enumerators;
  std::string file;
  // nullptr when `value` is not an enumerator
  const std::string* name_of(std::uint32_t value) const;
  std::optional<std::uint32_t> value_of(std::string_view name) const;
};

struct ConstDef {
  std::string scoped_name;
  TypeSpec type;     // as declared; enumerators: uint32 (their CDR representation)
  std::string file;  // IDL file stem that defines it
  std::string enum_name;  // enumerators: the enum's scoped name; empty for a declared const
  bool is_integer = true;
  std::int64_t integer = 0;
  double real = 0.0;
  std::string text;  // string constants
};

class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class TypeRegistry {
 public:
  // Parses one IDL text (file stem `file_name`) and adds its definitions.
  // Throws ParseError naming the file, line and problem.
  void add_idl(std::string_view file_name, std::string_view text);

  const StructDef* find_struct(std::string_view scoped_name) const;
  const EnumDef* find_enum(std::string_view scoped_name) const;
  const ConstDef* find_const(std::string_view scoped_name) const;
  std::vector<std::string> struct_names() const;
  // Constants and enumerators (enumerators are constants of their enclosing scope in IDL).
  std::vector<std::string> const_names() const;

  // Self-contained IDL text defining `type_name` (for MCAP omgidl schemas): the text
  // of the file that defines it (every EdgeFlight IDL file is self-contained).
  std::optional<std::string> schema_text(std::string_view type_name) const;

  // Accepts "a::b::T", "::a::b::T" and DDS-style "a::b::dds_::T_" spellings.
  static std::string normalize_name(std::string_view type_name);

  // internal, used by the parser
  void add_struct(StructDef def);
  void add_enum(EnumDef def);
  void add_const(ConstDef def);
  void add_typedef(const std::string& scoped_name, TypeSpec spec);
  const TypeSpec* find_typedef(std::string_view scoped_name) const;

 private:
  std::map<std::string, StructDef, std::less<>> structs_;
  std::map<std::string, EnumDef, std::less<>> enums_;
  std::map<std::string, ConstDef, std::less<>> consts_;
  std::map<std::string, TypeSpec, std::less<>> typedefs_;
  std::map<std::string, std::string, std::less<>> file_texts_;
};

// Builds a registry from any range of {name, text} items, e.g. edgeflight::msg::kIdlTexts.
template <class Range>
TypeRegistry make_registry(const Range& texts) {
  TypeRegistry registry;
  for (const auto& t : texts) registry.add_idl(t.name, t.text);
  return registry;
}

// The registry of every EdgeFlight topic type (idl/*.idl embedded at build time).
const TypeRegistry& builtin_registry();

}  // namespace edgeflight::introspection
