#include "edgeflight/runtime/app.hpp"

#include <cstdlib>
#include <iostream>
#include <vector>

#include <spdlog/spdlog.h>

#include "edgeflight/runtime/scheduling.hpp"
#include "edgeflight/runtime/logging.hpp"
#include "edgeflight/version/version.hpp"

namespace edgeflight::runtime {

void add_config_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--config", o.config_file, "YAML file overriding configuration defaults")->check(CLI::ExistingFile);
  app.add_flag("--print-config", o.print_config,
               "print the configuration in force (defaults, --config, options) as YAML and exit");
}

void add_common_options(CLI::App& app, CommonOptions& o, bool with_config) {
  if (const char* env = std::getenv("EF_DOMAIN_ID"); env != nullptr && *env != '\0') {
    o.domain_id = std::atoi(env);
  }
  app.add_option("--domain", o.domain_id, "DDS domain id (env EF_DOMAIN_ID)")->capture_default_str()
      ->check(CLI::Range(0, 232));
  app.add_option("--vehicle", o.vehicle, "vehicle name, the topic prefix")->capture_default_str();
  app.add_option("--profile", o.profile_file, "Fast DDS XML profiles file")->check(CLI::ExistingFile);
  app.add_option("--participant-profile", o.participant_profile, "participant profile name in the XML file");
  app.add_option("--log-level", o.log_level, "trace|debug|info|warn|error|critical|off (env EF_LOG_LEVEL)")
      ->capture_default_str();
  // Checked when the node starts, so that a missing file is named (CLI11 would only say "path").
  app.add_option("--security", o.security,
                 "DDS Security: DIR/ROLE made by deploy/security/make-pki.sh (e.g. out/pki/air); simple discovery only");
  app.add_option("--cpus", o.cpus,
                 "run every thread of this process on these CPUs, e.g. 1 or 0-1 (the air side shares one core: "
                 "no cross-core wake-up between its processes)")
      ->check([](const std::string& v) {
        try {
          parse_cpu_list(v);
          return std::string();
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
      });
  app.add_option("--rt-priority", o.rt_priority,
                 "run every thread of this process SCHED_FIFO at this priority (needs root or CAP_SYS_NICE; "
                 "downstream stages above upstream ones); 0: normal scheduling")
      ->check(CLI::Range(0, kMaxRtPriority));
  if (with_config) add_config_options(app, o);
}

NodeOptions node_options(const CommonOptions& o, const std::string& node_name) {
  NodeOptions n;
  n.name = node_name;
  n.vehicle = o.vehicle;
  n.domain_id = o.domain_id;
  n.profile_file = o.profile_file;
  n.participant_profile = o.participant_profile;
  n.security = o.security;
  return n;
}

int parse_command_line(const std::string& process_name, CLI::App& app, int argc, char** argv) {
  set_process_name(process_name);
  app.set_version_flag("--version", version::describe(process_name), "print the version and build commit, then exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a subcommand callback that already said why it failed
  } catch (const CLI::ParseError& e) {
    std::cerr << process_name << ": " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << process_name << ": " << e.what() << "\n";
    return 1;
  }
  return -1;
}

int run_main(const std::string& process_name, int argc, char** argv, CLI::App& app,
             const CommonOptions& common, const std::function<int()>& body) {
  if (const int rc = parse_command_line(process_name, app, argc, argv); rc >= 0) return rc;
  try {
    setup_logging(process_name, common.log_level);
  } catch (const std::exception& e) {
    std::cerr << process_name << ": " << e.what() << "\n";
    return 2;
  }
  try {
    if (!common.cpus.empty()) {
      const std::vector<int> cpus = parse_cpu_list(common.cpus);
      pin_to_cpus(cpus);  // before the first DDS entity: Fast DDS's threads inherit it
      spdlog::info("running on CPU {}", format_cpu_list(cpus));
    }
    if (common.rt_priority > 0) {
      set_realtime_priority(common.rt_priority);
      spdlog::info("running at real-time priority {} (SCHED_FIFO)", common.rt_priority);
    }
    return body();
  } catch (const std::exception& e) {
    std::cerr << process_name << ": " << e.what() << "\n";
    return 1;
  }
}

}  // namespace edgeflight::runtime
