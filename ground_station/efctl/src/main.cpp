// efctl: the EdgeFlight multi-tool.
#include <CLI/CLI.hpp>

#include <iostream>

#include "commands.hpp"
#ifdef EF_HAVE_OFFLINE
#include "offline/commands.hpp"
#endif

int main(int argc, char** argv) {
  CLI::App app{"efctl: inspect, record, replay and analyse EdgeFlight"};
  app.require_subcommand(1);
  edgeflight::efctl::add_inspection_commands(app);
#ifdef EF_HAVE_OFFLINE
  edgeflight::offline::add_commands(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    std::cerr << "efctl: " << e.what() << " (see efctl --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "efctl: " << e.what() << "\n";
    return 1;
  }
  return edgeflight::efctl::exit_status();
}
