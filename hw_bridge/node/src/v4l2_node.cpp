#include "hw_bridge/commands.hpp"

#include <stdexcept>

namespace edgeflight::hw_bridge {

int run_v4l2(const rt::CommonOptions&, const V4l2Args&) { throw std::runtime_error("v4l2: not implemented yet"); }

}  // namespace edgeflight::hw_bridge
