#include "tool_node.hpp"

#include "edgeflight/runtime/clock.hpp"

namespace edgeflight::efctl {

namespace dds = eprosima::fastdds::dds;

CLI::App* add_tool_subcommand(CLI::App& app, const std::string& name, const std::string& description,
                              runtime::CommonOptions& common) {
  auto* c = app.add_subcommand(name, description);
  common.log_level = "warn";  // before the options are added, so that --help shows it as the default
  runtime::add_common_options(*c, common, false);
  return c;
}

ToolNode::ToolNode(const runtime::CommonOptions& common, const std::string& name) : vehicle_(common.vehicle) {
  auto opts = runtime::node_options(common, name);
  opts.heartbeat_period_s = 0;
  opts.listener = &listener_;
  listener_.set_ros2(opts.ros2);  // before the participant exists: discovery starts with it
  node_ = std::make_unique<runtime::Node>(opts);
  listener_.set_own_prefix(guid_prefix_string(node_->participant()->guid().guidPrefix));
}

bool ToolNode::find_writer(const std::string& topic, double wait_s, EndpointInfo& out, std::string& error) {
  const std::string prefixed = vehicle_ + "/" + topic;
  const std::uint64_t deadline = runtime::monotonic_ns() + static_cast<std::uint64_t>(wait_s * 1e9);
  while (true) {
    if (listener_.writer_for(topic, out) || listener_.writer_for(prefixed, out)) return true;
    if (runtime::monotonic_ns() >= deadline || node_->executor().stopping()) break;
    node_->executor().spin_for(50'000'000);
  }
  error = "no writer on topic '" + topic + "' (nor '" + prefixed + "') after " + std::to_string(wait_s) +
          " s on domain " + std::to_string(node_->options().domain_id) +
          (node_->options().ros2 ? " (ROS 2 wire names: looked for 'rt/" + prefixed + "')" : std::string());
  return false;
}

runtime::Subscription<runtime::RawSample>& ToolNode::subscribe(const EndpointInfo& writer, int depth,
                                                     runtime::Subscription<runtime::RawSample>::Callback cb) {
  dds::DataReaderQos qos = runtime::builtin_reader_qos(runtime::QosPreset::kSensor);
  if (writer.reliable) qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  if (writer.transient_local) qos.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos.history().depth = depth;
  const auto* known = runtime::find_known_type(writer.type);
  const std::uint32_t max_bytes = known != nullptr ? known->max_serialized_bytes : 1u << 20;
  return node_->subscribe_raw(writer.topic, writer.type, max_bytes, qos, std::move(cb));
}

}  // namespace edgeflight::efctl
