#include <CLI/CLI.hpp>

#include "offline/offline.hpp"

namespace edgeflight::offline {
void add_eval_command(CLI::App&) {}
}  // namespace edgeflight::offline
