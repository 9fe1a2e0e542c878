#include "edgeflight/ros2_msgs/msg_package.hpp"

#include <cctype>
#include <numeric>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "edgeflight/runtime/ros2_names.hpp"

namespace edgeflight::ros2_msgs {

namespace intro = edgeflight::introspection;
using Kind = intro::TypeSpec::Kind;

namespace {
constexpr std::string_view kModule = "edgeflight::msg::";

// rosidl's rules (rosidl_adapter/parser.py): message names PascalCase, field names lower case
// with single underscores between words, constant names upper case.
const std::regex kMessageName("[A-Z][A-Za-z0-9]*");
const std::regex kFieldName("[a-z][a-z0-9]*(_[a-z0-9]+)*");
const std::regex kConstantName("[A-Z]([A-Z0-9_]?[A-Z0-9]+)*");

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument("ROS 2 message package: " + where + ": " + what);
}

std::string simple_name(const std::string& scoped) {
  const auto p = scoped.rfind("::");
  return p == std::string::npos ? scoped : scoped.substr(p + 2);
}

std::string_view primitive_msg_type(intro::Primitive p) {
  using P = intro::Primitive;
  switch (p) {
    case P::kBool: return "bool";
    case P::kOctet: return "uint8";
    case P::kChar: return "char";
    case P::kInt8: return "int8";
    case P::kUInt8: return "uint8";
    case P::kInt16: return "int16";
    case P::kUInt16: return "uint16";
    case P::kInt32: return "int32";
    case P::kUInt32: return "uint32";
    case P::kInt64: return "int64";
    case P::kUInt64: return "uint64";
    case P::kFloat32: return "float32";
    case P::kFloat64: return "float64";
  }
  return "uint8";
}

// The .msg spelling of a non-collection type; enums used are collected in `enums`.
std::string element_type(const intro::TypeRegistry& registry, const intro::TypeSpec& t, const std::string& where,
                         std::vector<const intro::EnumDef*>& enums) {
  switch (t.kind) {
    case Kind::kPrimitive: return std::string(primitive_msg_type(t.primitive));
    case Kind::kString: return t.bound == 0 ? "string" : "string<=" + std::to_string(t.bound);
    case Kind::kStruct: return msg_name(t.name);
    case Kind::kEnum: {
      const auto* e = registry.find_enum(t.name);
      if (e == nullptr) fail(where, "unknown enum " + t.name);
      if (std::find(enums.begin(), enums.end(), e) == enums.end()) enums.push_back(e);
      return "uint32";
    }
    case Kind::kSequence:
    case Kind::kArray: fail(where, "a sequence or array of sequences or arrays has no ROS 2 equivalent");
  }
  fail(where, "unsupported type");
}

std::string field_type(const intro::TypeRegistry& registry, const intro::TypeSpec& t, const std::string& where,
                       std::vector<const intro::EnumDef*>& enums) {
  if (t.kind == Kind::kSequence) {
    return element_type(registry, *t.element, where, enums) +
           (t.bound == 0 ? "[]" : "[<=" + std::to_string(t.bound) + "]");
  }
  if (t.kind == Kind::kArray) {
    // T[N][M] is N*M consecutive elements in CDR either way.
    const std::uint64_t n = std::accumulate(t.dims.begin(), t.dims.end(), std::uint64_t{1},
                                            [](std::uint64_t a, std::uint32_t d) { return a * d; });
    return element_type(registry, *t.element, where, enums) + "[" + std::to_string(n) + "]";
  }
  return element_type(registry, t, where, enums);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string constant_line(const intro::ConstDef& c, const std::string& where) {
  const std::string name = simple_name(c.scoped_name);
  if (!std::regex_match(name, kConstantName)) fail(where, "constant '" + name + "' is not an upper-case ROS 2 constant name");
  if (c.type.kind == Kind::kString) {
    std::string quoted = "\"";
    for (char ch : c.text) quoted += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
    return "string " + name + "=" + quoted + "\"";
  }
  if (c.type.kind != Kind::kPrimitive) fail(where, "constant '" + name + "' is neither a number nor a string");
  std::ostringstream os;
  os << primitive_msg_type(c.type.primitive) << " " << name << "=";
  if (c.is_integer) {
    if (c.type.primitive == intro::Primitive::kBool) {
      os << (c.integer != 0 ? "true" : "false");
    } else {
      os << c.integer;
    }
  } else {
    os.precision(17);
    os << c.real;
  }
  return os.str();
}
}  // namespace

std::string msg_name(const std::string& scoped_name) {
  if (scoped_name.rfind(kModule, 0) != 0) fail(scoped_name, "only types of module edgeflight::msg have a ROS 2 message");
  const std::string name = scoped_name.substr(kModule.size());
  if (!std::regex_match(name, kMessageName)) fail(scoped_name, "'" + name + "' is not a PascalCase ROS 2 message name");
  return name;
}

std::string msg_text(const intro::TypeRegistry& registry, const std::string& scoped_name) {
  const auto* s = registry.find_struct(scoped_name);
  if (s == nullptr) fail(scoped_name, "no such struct");
  const std::string name = msg_name(scoped_name);
  std::vector<const intro::EnumDef*> enums;
  std::vector<std::string> fields;
  std::set<std::string> field_names;
  for (const auto& f : s->fields) {
    const std::string where = scoped_name + "." + f.name;
    const std::string field = lower(f.name);
    if (!std::regex_match(field, kFieldName)) fail(where, "'" + field + "' is not a valid ROS 2 field name");
    if (!field_names.insert(field).second) fail(where, "two fields are '" + field + "' once lower-cased");
    fields.push_back(field_type(registry, f.type, where, enums) + " " + field);
  }
  std::ostringstream os;
  os << "# " << name << " (generated from " << s->file << ".idl; same CDR layout as the DDS type "
     << runtime::wire_type_name(scoped_name, true) << ")\n";
  // IDL constants of the message's own file (ROS 2 has no constants outside a message).
  bool any_const = false;
  for (const auto& cn : registry.const_names()) {
    const auto* c = registry.find_const(cn);
    if (c->file != s->file || !c->enum_name.empty()) continue;
    os << constant_line(*c, scoped_name) << "\n";
    any_const = true;
  }
  for (const auto* e : enums) {
    os << "# " << simple_name(e->scoped_name) << " (enum, carried as uint32)\n";
    for (const auto& [n, v] : e->enumerators) {
      intro::ConstDef c;
      c.scoped_name = n;
      c.type.primitive = intro::Primitive::kUInt32;
      c.integer = v;
      os << constant_line(c, scoped_name) << "\n";
    }
    any_const = true;
  }
  if (any_const) os << "\n";
  for (const auto& f : fields) os << f << "\n";
  return os.str();
}

}  // namespace edgeflight::ros2_msgs

namespace edgeflight::ros2_msgs {

std::vector<PackageFile> package_files(const intro::TypeRegistry& registry, const std::string& version) {
  if (!std::regex_match(version, std::regex("[0-9]+\\.[0-9]+\\.[0-9]+"))) {
    fail("package.xml", "version '" + version + "' is not X.Y.Z");
  }
  const std::string package(runtime::kRos2Package);
  std::vector<PackageFile> files;
  std::string msg_list;
  for (const auto& scoped : registry.struct_names()) {
    const std::string path = "msg/" + msg_name(scoped) + ".msg";
    files.push_back({path, msg_text(registry, scoped)});
    msg_list += "  \"" + path + "\"\n";
  }
  if (msg_list.empty()) fail("package", "no struct to make a message of");
  files.push_back({"package.xml", R"(<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>)" + package + R"(</name>
  <version>)" + version + R"(</version>
  <description>EdgeFlight's topic types as ROS 2 messages (generated from EdgeFlight's IDL), for ROS 2 tools on a stack run with --ros2</description>
  <maintainer email="edgeflight@example.invalid">EdgeFlight</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
)"});
  files.push_back({"CMakeLists.txt", "# Generated from EdgeFlight's IDL; build it in a colcon workspace.\n"
                                     "cmake_minimum_required(VERSION 3.8)\n"
                                     "project(" + package + ")\n"
                                     "find_package(ament_cmake REQUIRED)\n"
                                     "find_package(rosidl_default_generators REQUIRED)\n"
                                     "rosidl_generate_interfaces(${PROJECT_NAME}\n" + msg_list + ")\n"
                                     "ament_export_dependencies(rosidl_default_runtime)\n"
                                     "ament_package()\n"});
  return files;
}

}  // namespace edgeflight::ros2_msgs
