#pragma once
// Which EdgeFlight a binary is: the project version (CMake's project()) and the git commit it was
// built from ("unknown" when built outside a git checkout, "-dirty" when the tree had local changes).
#include <string>

namespace edgeflight::version {
const char* project_version();
const char* commit();
// "NAME 0.1.0 (commit 0123456789ab)": what --version prints and recordings store.
std::string describe(const std::string& process_name);
}  // namespace edgeflight::version
