#include "edgeflight/runtime/node_info.hpp"

#include <unistd.h>

#include <mutex>
#include <stdexcept>

#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/version/version.hpp"

namespace edgeflight::runtime {

namespace {
// Bounds of NodeInfo's strings (idl/NodeInfo.idl).
constexpr std::size_t kMaxConfigBytes = 65535;
constexpr std::size_t kMaxNameBytes = 63;

struct Process {
  std::mutex mutex;
  std::string name;
  std::string config_yaml;
};
Process& process() {
  static Process p;
  return p;
}
}  // namespace

void set_process_name(const std::string& name) {
  std::lock_guard l(process().mutex);
  process().name = name;
}

void set_config_in_force(const std::string& yaml) {
  std::lock_guard l(process().mutex);
  process().config_yaml = yaml;
}

msg::NodeInfo node_info(const std::string& vehicle, const std::string& node, const std::string& host) {
  std::lock_guard l(process().mutex);
  const std::string& yaml = process().config_yaml;
  if (yaml.size() > kMaxConfigBytes) {
    throw std::length_error("the configuration in force is " + std::to_string(yaml.size()) +
                            " bytes of YAML, NodeInfo carries at most " + std::to_string(kMaxConfigBytes));
  }
  msg::NodeInfo info;
  info.stamp_ns(realtime_ns());
  info.vehicle(vehicle.substr(0, kMaxNameBytes));
  info.node(node.substr(0, kMaxNameBytes));
  info.host(host.substr(0, kMaxNameBytes));
  info.pid(static_cast<std::uint32_t>(getpid()));
  info.version(version::describe(process().name.empty() ? node : process().name).substr(0, 255));
  info.config_yaml(yaml);
  return info;
}

}  // namespace edgeflight::runtime
