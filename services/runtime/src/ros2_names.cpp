#include "edgeflight/runtime/ros2_names.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace edgeflight::runtime {

namespace {
constexpr std::string_view kEdgeFlightModule = "edgeflight::msg::";

std::string ros2_module() { return std::string(kRos2Package) + "::msg::dds_::"; }

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

// A plain type name (no scope), the only kind the EdgeFlight module holds.
bool is_simple_name(std::string_view s) {
  return !s.empty() && s.find(':') == std::string_view::npos;
}
}  // namespace

std::string wire_topic_name(std::string_view topic, bool ros2) {
  return ros2 ? std::string(kRos2TopicPrefix) + std::string(topic) : std::string(topic);
}

std::optional<std::string> topic_from_wire(std::string_view wire, bool ros2) {
  if (!ros2) return std::string(wire);
  if (!starts_with(wire, kRos2TopicPrefix) || wire.size() == kRos2TopicPrefix.size()) return std::nullopt;
  return std::string(wire.substr(kRos2TopicPrefix.size()));
}

std::string wire_type_name(std::string_view type_name, bool ros2) {
  if (!ros2 || !starts_with(type_name, kEdgeFlightModule)) return std::string(type_name);
  const std::string_view simple = type_name.substr(kEdgeFlightModule.size());
  if (!is_simple_name(simple)) return std::string(type_name);
  return ros2_module() + std::string(simple) + "_";
}

std::string type_from_wire(std::string_view wire, bool ros2) {
  const std::string module = ros2_module();
  if (!ros2 || !starts_with(wire, module) || wire.back() != '_') return std::string(wire);
  const std::string_view simple = wire.substr(module.size(), wire.size() - module.size() - 1);
  if (!is_simple_name(simple)) return std::string(wire);
  return std::string(kEdgeFlightModule) + std::string(simple);
}

bool ros2_from_env_value(const char* value) {
  if (value == nullptr) return false;
  std::string v(value);
  std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (v.empty() || v == "0" || v == "false" || v == "no" || v == "off") return false;
  if (v == "1" || v == "true" || v == "yes" || v == "on") return true;
  throw std::invalid_argument(std::string(kRos2EnvVar) + "='" + value + "' is neither 1/true/yes/on nor 0/false/no/off");
}

}  // namespace edgeflight::runtime
