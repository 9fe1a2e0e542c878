#pragma once
// The participant a command-line tool uses: no heartbeat (a tool is not part of the vehicle),
// a discovery listener, and helpers to find a topic's writer and subscribe to it as raw bytes.
#include <memory>
#include <string>

#include "discovery.hpp"
#include "edgeflight/runtime/app.hpp"
#include "edgeflight/runtime/node.hpp"

namespace edgeflight::efctl {

// A subcommand whose tool joins the domain: the common DDS options (no --config) and logging at
// "warn" by default, so that what the tool prints is not buried under the runtime's info lines.
CLI::App* add_tool_subcommand(CLI::App& app, const std::string& name, const std::string& description,
                              runtime::CommonOptions& common);

class ToolNode {
 public:
  ToolNode(const runtime::CommonOptions& common, const std::string& name);

  runtime::Node& node() { return *node_; }
  DiscoveryListener& discovery() { return listener_; }

  // Resolves TOPIC as given or as "<vehicle>/TOPIC"; waits up to `wait_s` for a writer.
  // Returns false (with a one-line reason in `error`) when none appears.
  bool find_writer(const std::string& topic, double wait_s, EndpointInfo& out, std::string& error);

  // A reader whose QoS is compatible with the writer found (reliable/transient-local when it is).
  runtime::Subscription<runtime::RawSample>& subscribe(const EndpointInfo& writer, int depth,
                                              runtime::Subscription<runtime::RawSample>::Callback cb);

 private:
  DiscoveryListener listener_;
  std::unique_ptr<runtime::Node> node_;
  std::string vehicle_;
};

}  // namespace edgeflight::efctl
