#pragma once
// Which type and QoS preset each EdgeFlight topic has, for tools that publish or subscribe by name
// (efctl pub) without a compile-time type. The services' own advertise/subscribe calls are what
// this table describes; runtime_unit_test checks it against topics.hpp and the known types.
#include <string>
#include <string_view>
#include <vector>

#include "edgeflight/runtime/qos.hpp"

namespace edgeflight::runtime {

struct TopicEntry {
  std::string_view suffix;  // topics.hpp name: "<vehicle>/<suffix>", or the whole name when !vehicle_prefixed
  std::string type_name;    // as DDS announces it, e.g. "edgeflight::msg::VelocityReference"
  QosPreset preset;
  bool vehicle_prefixed = true;
};

const std::vector<TopicEntry>& topic_catalog();

// The entry of "pocket1/ground/command", "ground/command" or "edgeflight/heartbeat"; nullptr when
// the name is none of them.
const TopicEntry* find_topic_entry(std::string_view name);

}  // namespace edgeflight::runtime
