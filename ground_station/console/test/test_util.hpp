#pragma once
// Helpers shared by the console's unit tests.
#include <functional>
#include <stdexcept>
#include <string>

#include "edgeflight/console/types.hpp"

namespace edgeflight::console::testing {

inline HeartbeatSample heartbeat(const std::string& vehicle, const std::string& node = "controller_service") {
  HeartbeatSample h;
  h.vehicle = vehicle;
  h.node = node;
  h.host = "host";
  h.pid = 42;
  h.state = NodeState::kActive;
  return h;
}

// The message of the std::invalid_argument `fn` throws; "no exception" when it does not throw.
inline std::string invalid_argument_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

}  // namespace edgeflight::console::testing
