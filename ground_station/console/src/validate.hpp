#pragma once
// The one error format every console validate() uses: "key: value V outside allowed range R".
#include <sstream>
#include <stdexcept>
#include <string>

namespace edgeflight::console::detail {

inline void require(bool ok, const std::string& key, double value, const std::string& allowed) {
  if (ok) return;
  std::ostringstream os;
  os << key << ": value " << value << " outside allowed range " << allowed;
  throw std::invalid_argument(os.str());
}

}  // namespace edgeflight::console::detail
