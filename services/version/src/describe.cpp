#include "edgeflight/version/version.hpp"

namespace edgeflight::version {
std::string describe(const std::string& process_name) {
  return process_name + " " + project_version() + " (commit " + commit() + ")";
}
}  // namespace edgeflight::version
