#pragma once
// What every EdgeFlight main shares: common options, logging set-up, one-line start-up errors.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <functional>
#include <string>

#include "edgeflight/config/yaml.hpp"
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/node_info.hpp"

namespace edgeflight::runtime {

struct CommonOptions {
  int domain_id = 0;
  std::string vehicle = "pocket1";
  std::string profile_file;
  std::string participant_profile;
  std::string log_level = "info";
  std::string config_file;
  std::string security;  // DIR/ROLE (deploy/security/make-pki.sh), empty: no DDS Security
  bool print_config = false;
  std::string cpus;      // CPU list for the whole process (scheduling.hpp), empty: wherever the kernel likes
  int rt_priority = 0;   // SCHED_FIFO priority for the whole process, 0: the normal scheduler
  bool ros2 = false;     // ROS 2 wire names (ros2_names.hpp)
};

// Adds --domain, --vehicle, --profile, --participant-profile, --log-level, --security, --cpus, --rt-priority,
// --ros2 and (with_config) --config, --print-config. EF_DOMAIN_ID, when set, gives the default domain
// and EF_ROS2=1 the ROS 2 wire mode (so a whole launch can move domains or switch naming); an EF_ROS2
// value that is neither on nor off makes parsing fail (bad usage).
void add_common_options(CLI::App& app, CommonOptions& o, bool with_config = true);
// Only --config and --print-config, for tools without DDS (efctl flow / eval).
void add_config_options(CLI::App& app, CommonOptions& o);

NodeOptions node_options(const CommonOptions& o, const std::string& node_name);

// The configuration in force: `cfg` (its defaults) overridden by the --config file, then by
// `cli` (command-line options that override keys), validated. With --print-config it is printed
// to stdout as YAML that --config accepts back, and configure() returns true: the caller exits 0.
// The same YAML is what this process's NodeInfo carries (node_info.hpp).
// Throws config::ConfigError naming the file and the full key path.
template <typename T>
bool configure(const CommonOptions& o, T& cfg, const std::function<void(T&)>& cli = {}) {
  if (!o.config_file.empty()) config::load_yaml_file(o.config_file, cfg);
  if (cli) cli(cfg);
  config::validate(cfg);
  const std::string text = config::to_yaml(cfg);
  set_config_in_force(text);
  if (!o.print_config) return false;
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
  return true;
}

// Parses the command line. Returns the exit status when the process should stop here (help: 0,
// bad usage: 2, after a one-line message on stderr), or -1 to go on.
int parse_command_line(const std::string& process_name, CLI::App& app, int argc, char** argv);

// Parses the command line, sets up logging, applies --cpus and --rt-priority, then runs `body`. Turns every start-up exception
// into one line on stderr: exit 2 for bad usage, 1 for anything else. `body` returns the
// process's exit status.
int run_main(const std::string& process_name, int argc, char** argv, CLI::App& app,
             const CommonOptions& common, const std::function<int()>& body);

// A service's own command-line options beyond the common ones: `add` registers them, `apply`
// lays what they say over the configuration after --config (and before it is validated).
template <typename Config>
struct ServiceOptions {
  std::function<void(CLI::App&)> add;
  std::function<void(Config&)> apply;
};

// A service's whole main: the common options (and `options`), its `Config` (--config,
// --print-config), a node named `node_name`, then `run(node, config)`, which builds the service
// on the node and spins.
template <typename Config>
int run_service(const std::string& process_name, const std::string& description, const std::string& node_name,
                int argc, char** argv, const std::function<int(Node&, const Config&)>& run,
                const ServiceOptions<Config>& options = {}) {
  CLI::App app{description};
  CommonOptions common;
  add_common_options(app, common);
  if (options.add) options.add(app);
  return run_main(process_name, argc, argv, app, common, [&] {
    Config config;
    if (configure(common, config, options.apply)) return 0;
    Node node(node_options(common, node_name));
    return run(node, config);
  });
}

}  // namespace edgeflight::runtime
