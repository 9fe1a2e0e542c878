// Test driver for the offline commands until (and besides) the real efctl: `ef_offline_cli flow ...`.
#include <CLI/CLI.hpp>

#include "edgeflight/offline/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"EdgeFlight offline tools (test driver for efctl flow / eval)"};
  app.require_subcommand(1);
  edgeflight::offline::add_commands(app);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
