// efctl nodes: the processes on the domain, from their heartbeats and from discovery.
//
// A participant is named "<vehicle>/<node>" (runtime::Node) and its heartbeat carries vehicle and
// node, so the two are joined by that name; participants that send no heartbeat (tools, foreign
// DDS programs) are listed too, by name and GUID prefix.
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "commands.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "recording.hpp"
#include "tool_node.hpp"

namespace edgeflight::efctl {

namespace {

struct NodesArgs {
  runtime::CommonOptions common;
  double duration_s = 2.0;
  bool watch = false;
  double period_s = 1.0;
};

struct Beat {
  msg::Heartbeat hb;
  std::uint64_t received_ns = 0;  // monotonic
};

const char* state_name(msg::NodeState s) {
  switch (s) {
    case msg::NODE_STARTING: return "STARTING";
    case msg::NODE_ACTIVE: return "ACTIVE";
    case msg::NODE_DEGRADED: return "DEGRADED";
    case msg::NODE_STOPPING: return "STOPPING";
  }
  return "?";
}

void print_table(const std::map<std::string, Beat>& beats, const std::map<std::string, std::string>& participants) {
  const std::uint64_t now = runtime::monotonic_ns();
  std::printf("%-32s %-9s %8s %-16s %10s %8s  %-26s %s\n", "NODE", "STATE", "PID", "HOST", "UPTIME_S", "AGE_S",
              "GUID_PREFIX", "DETAIL");
  std::map<std::string, std::string> prefix_of;  // participant name -> guid prefix (first one)
  for (const auto& [prefix, name] : participants) prefix_of.emplace(name, prefix);
  for (const auto& [name, b] : beats) {
    const auto it = prefix_of.find(name);
    std::printf("%-32s %-9s %8u %-16s %10.1f %8.1f  %-26s %s\n", name.c_str(), state_name(b.hb.state()), b.hb.pid(),
                b.hb.host().c_str(), b.hb.uptime_s(), static_cast<double>(now - b.received_ns) * 1e-9,
                it != prefix_of.end() ? it->second.c_str() : "(not discovered)", b.hb.detail().c_str());
  }
  for (const auto& [prefix, name] : participants) {
    if (beats.count(name) != 0) continue;
    std::printf("%-32s %-9s %8s %-16s %10s %8s  %-26s %s\n", name.empty() ? "(unnamed)" : name.c_str(), "-", "-", "-",
                "-", "-", prefix.c_str(), "(no heartbeat)");
  }
  std::fflush(stdout);
}

int run_nodes(const NodesArgs& a) {
  ToolNode tool(a.common, "efctl_nodes");
  std::map<std::string, Beat> beats;  // "<vehicle>/<node>" -> its newest heartbeat
  tool.node().subscribe<msg::Heartbeat>(std::string(runtime::topic::kHeartbeat), runtime::QosPreset::kState,
                                        [&](const msg::Heartbeat& hb, const runtime::SampleMeta&) {
                                          auto& b = beats[hb.vehicle().to_string() + "/" + hb.node().to_string()];
                                          b.hb = hb;
                                          b.received_ns = runtime::monotonic_ns();
                                        });
  tool.node().executor().spin_for(static_cast<std::uint64_t>(a.duration_s * 1e9));
  if (!a.watch) {
    print_table(beats, tool.discovery().participant_names());
    return 0;
  }
  while (!tool.node().executor().stopping()) {
    std::printf("\n");
    print_table(beats, tool.discovery().participant_names());
    tool.node().executor().spin_for(static_cast<std::uint64_t>(a.period_s * 1e9));
  }
  return 0;
}

}  // namespace

void add_nodes_command(CLI::App& app) {
  auto a = std::make_shared<NodesArgs>();
  auto* c = add_tool_subcommand(app, "nodes",
                                "processes on the domain, one line each: heartbeat (state, pid, host, uptime, age,\n"
                                "  detail) joined to discovery by participant name; participants without a\n"
                                "  heartbeat are listed with their GUID prefix",
                                a->common);
  c->add_option("--duration", a->duration_s, "seconds to listen before the (first) table")->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  c->add_flag("--watch", a->watch, "print the table again every --period seconds until Ctrl-C");
  c->add_option("--period", a->period_s, "seconds between tables with --watch")->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  c->final_callback([a] { exit_status() = recording::run_logged(a->common, "nodes", [a] { return run_nodes(*a); }); });
}

}  // namespace edgeflight::efctl
