#pragma once
// What every EdgeFlight main shares: common options, logging set-up, one-line start-up errors.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

#include "edgeflight/runtime/config.hpp"
#include "edgeflight/runtime/node.hpp"

namespace edgeflight::runtime {

struct CommonOptions {
  int domain_id = 0;
  std::string vehicle = "pocket1";
  std::string profile_file;
  std::string participant_profile;
  std::string log_level = "info";
  std::string config_file;
  std::string security;  // DIR/ROLE (deploy/security/make-pki.sh), empty: no DDS Security
};

// Adds --domain, --vehicle, --profile, --participant-profile, --log-level, --security, --config.
// EF_DOMAIN_ID, when set, gives the default domain (so a whole launch can move domains).
void add_common_options(CLI::App& app, CommonOptions& o, bool with_config = true);

NodeOptions node_options(const CommonOptions& o, const std::string& node_name);

// The YAML overrides named by --config (empty when none).
YamlOverrides load_overrides(const CommonOptions& o);

// Parses the command line. Returns the exit status when the process should stop here (help: 0,
// bad usage: 2, after a one-line message on stderr), or -1 to go on.
int parse_command_line(const std::string& process_name, CLI::App& app, int argc, char** argv);

// Parses the command line, sets up logging, then runs `body`. Turns every start-up exception
// into one line on stderr: exit 2 for bad usage, 1 for anything else. `body` returns the
// process's exit status.
int run_main(const std::string& process_name, int argc, char** argv, CLI::App& app,
             const CommonOptions& common, const std::function<int()>& body);

}  // namespace edgeflight::runtime
