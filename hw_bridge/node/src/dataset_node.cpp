#include "hw_bridge/commands.hpp"

#include <stdexcept>

namespace edgeflight::hw_bridge {

int run_dataset(const rt::CommonOptions&, const DatasetArgs&) { throw std::runtime_error("dataset: not implemented yet"); }

}  // namespace edgeflight::hw_bridge
