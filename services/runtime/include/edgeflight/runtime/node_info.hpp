#pragma once
// What this process runs with (its name, version and configuration in force), so that a recorder
// can ask: set during start-up (parse_command_line, configure), published once by every Node that
// has a heartbeat on the fleet-wide NodeInfo topic, reliable and transient-local.
#include <string>

#include "NodeInfo.h"

namespace edgeflight::runtime {

// The process name --version describes (parse_command_line sets it).
void set_process_name(const std::string& name);
// The configuration in force as YAML (configure sets it; empty for processes without one).
void set_config_in_force(const std::string& yaml);

// This process's NodeInfo for a node on `vehicle` named `node`; throws std::length_error when the
// configuration does not fit the message (a start-up error, never a cut configuration).
msg::NodeInfo node_info(const std::string& vehicle, const std::string& node, const std::string& host);

}  // namespace edgeflight::runtime
