#pragma once
// The console's DDS side: converts IDL samples to the core's plain types and back, subscribes to
// every vehicle the core knows (new ones appear through heartbeats), and publishes the commands
// and references the core's tick() produced. Everything runs on the node's executor thread.
#include <cstdint>
#include <map>
#include <string>

#include "edgeflight/console/console.hpp"
#include "edgeflight/runtime/node.hpp"

namespace edgeflight::console {

// IDL → core. Unknown enum values map to kUnknown.
HeartbeatSample from_msg(const msg::Heartbeat& m);
StatusSample from_msg(const msg::ControllerStatus& m);
VelocitySample from_msg(const msg::VelocityEstimate& m);
TruthSample from_msg(const msg::GroundTruth& m);
FlowSample from_msg(const msg::EdgeFlowResult& m);
msg::CommandKind to_msg(CommandKind k);

class ConsoleNode {
 public:
  // Subscribes to the heartbeat and to every vehicle already in the console's fleet.
  ConsoleNode(runtime::Node& node, Console& console, std::string issuer = "ground_console");

  // Subscribes to the vehicle's outputs and advertises its command and reference topics; once.
  void attach(const std::string& vehicle);
  // Publishes commands and references (stamped now) and reports matched readers to the console.
  void publish(const Outbox& out);
  void update_matched();

  std::uint64_t commands_published() const { return commands_published_; }
  std::uint64_t references_published() const { return references_published_; }
  std::uint64_t publish_failures() const { return publish_failures_; }

 private:
  struct Endpoints {
    runtime::Publisher<msg::Command>* command = nullptr;
    runtime::Publisher<msg::VelocityReference>* reference = nullptr;
    // The command in flight: retries carry its first stamp, so a vehicle that de-duplicates on
    // (seq, stamp) drops a retry it already handled, and one that checks age rejects a stale one.
    std::uint32_t inflight_seq = 0;
    std::uint64_t inflight_stamp_ns = 0;
  };

  runtime::Node& node_;
  Console& console_;
  std::string issuer_;
  std::map<std::string, Endpoints> vehicles_;
  msg::Command command_msg_;
  msg::VelocityReference reference_msg_;
  std::uint64_t commands_published_ = 0;
  std::uint64_t references_published_ = 0;
  std::uint64_t publish_failures_ = 0;
};

}  // namespace edgeflight::console
