#pragma once
// The participant a command-line tool uses: no heartbeat (a tool is not part of the vehicle),
// a discovery listener, and helpers to find a topic's writer and subscribe to it as raw bytes.
#include <memory>
#include <string>

#include "discovery.hpp"
#include "runtime/app.hpp"
#include "runtime/node.hpp"

namespace edgeflight::efctl {

class ToolNode {
 public:
  ToolNode(const rt::CommonOptions& common, const std::string& name);

  rt::Node& node() { return *node_; }
  DiscoveryListener& discovery() { return listener_; }

  // Resolves TOPIC as given or as "<vehicle>/TOPIC"; waits up to `wait_s` for a writer.
  // Returns false (with a one-line reason in `error`) when none appears.
  bool find_writer(const std::string& topic, double wait_s, EndpointInfo& out, std::string& error);

  // A reader whose QoS is compatible with the writer found (reliable/transient-local when it is).
  rt::Subscription<rt::RawSample>& subscribe(const EndpointInfo& writer, int depth,
                                              rt::Subscription<rt::RawSample>::Callback cb);

 private:
  DiscoveryListener listener_;
  std::unique_ptr<rt::Node> node_;
  std::string vehicle_;
};

}  // namespace edgeflight::efctl
