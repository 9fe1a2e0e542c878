// efctl pub: publish a sample of any EdgeFlight type from YAML or JSON on the command line.
//
// The type comes from --type, else from the topic's name (runtime topic catalog), else from an
// endpoint already on the topic. The value is checked field by field against the type's IDL before
// the tool joins the domain (exit 2 naming the field), encoded as CDR and written through a raw
// writer with the QoS the topic's own writers use, after a reader has matched. Nothing here is
// privileged: a Command or VelocityReference is obeyed or refused by the controller's authority
// rules exactly as from any other ground participant (its issuer field says who sends it).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/print.hpp"
#include "edgeflight/introspection/yaml_value.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/raw_type.hpp"
#include "edgeflight/runtime/topic_catalog.hpp"
#include "edgeflight/runtime/topics.hpp"
#include "recording.hpp"
#include "tool_node.hpp"

namespace edgeflight::efctl {

namespace dds = eprosima::fastdds::dds;
namespace intro = edgeflight::introspection;

namespace {

constexpr int kExitBadValue = 2;

struct PubArgs {
  runtime::CommonOptions common;
  std::string topic;
  std::string value = "{}";
  std::string type;
  double rate_hz = 1.0;
  int count = 1;
  double wait_s = 5.0;
  bool quiet = false;
};

// --type as given ("edgeflight::msg::Command", DDS spelling) or short ("Command"); "" when unknown.
std::string resolve_type(const std::string& given) {
  const auto& registry = intro::builtin_registry();
  for (const std::string& name : {intro::TypeRegistry::normalize_name(given), "edgeflight::msg::" + given}) {
    if (registry.find_struct(name) != nullptr) return name;
  }
  return "";
}

struct Prepared {
  intro::Value value;
  bool fill_stamp = false;  // stamp_ns exists and was not given
  bool count_seq = false;   // seq exists and was not given
};

// Parses the value for `type`; prints the error and returns false when it does not fit.
bool prepare(const std::string& type, const std::string& text, Prepared& out) {
  const auto r = intro::value_from_yaml(intro::builtin_registry(), type, text);
  if (!r.ok) {
    std::cerr << "efctl pub: " << r.error << "\n";
    return false;
  }
  out.value = r.value;
  const auto given = [&](const char* f) { return std::find(r.given.begin(), r.given.end(), f) != r.given.end(); };
  out.fill_stamp = out.value.find("stamp_ns") != nullptr && !given("stamp_ns");
  out.count_seq = out.value.find("seq") != nullptr && !given("seq");
  return true;
}

intro::Value* field(intro::Value& v, const char* name) {
  for (auto& [n, x] : v.fields)
    if (n == name) return &x;
  return nullptr;
}

int run_pub(const PubArgs& a) {
  const runtime::TopicEntry* entry = runtime::find_topic_entry(a.topic);
  if (entry != nullptr && !entry->vehicle_prefixed) {
    // The fleet-wide topics (heartbeat, node info) speak for a process about itself: a sample from a
    // shell would make a dead node look alive or put a false configuration into every recording.
    std::cerr << "efctl pub: '" << a.topic << "' is written only by the process it describes\n";
    return kExitBadValue;
  }
  std::string topic = a.topic;
  if (entry != nullptr && entry->vehicle_prefixed && a.topic == entry->suffix) {
    topic = runtime::vehicle_topic(a.common.vehicle, entry->suffix);
  }
  std::string type;
  if (!a.type.empty()) {
    type = resolve_type(a.type);
    if (type.empty()) {
      std::string known;
      for (const auto& n : intro::builtin_registry().struct_names()) known += (known.empty() ? "" : ", ") + n;
      std::cerr << "efctl pub: unknown type '" << a.type << "' (known: " << known << ")\n";
      return kExitBadValue;
    }
    if (entry != nullptr && intro::TypeRegistry::normalize_name(entry->type_name) != type) {
      std::cerr << "efctl pub: topic '" << topic << "' carries " << entry->type_name << ", not " << type << "\n";
      return kExitBadValue;
    }
  } else if (entry != nullptr) {
    type = intro::TypeRegistry::normalize_name(entry->type_name);
  }
  Prepared sample;
  if (!type.empty() && !prepare(type, a.value, sample)) return kExitBadValue;

  ToolNode tool(a.common, "efctl_pub");
  dds::DataWriterQos qos = entry != nullptr ? runtime::writer_qos(entry->preset, tool.node().dds_publisher())
                                            : runtime::builtin_writer_qos(runtime::QosPreset::kSensor);
  std::string wire_type = entry != nullptr ? entry->type_name : type;
  if (entry == nullptr) {
    // Not an EdgeFlight topic name: take type and QoS from who is already on it.
    const std::string prefixed = a.common.vehicle + "/" + a.topic;
    const std::uint64_t deadline = runtime::monotonic_ns() + static_cast<std::uint64_t>(a.wait_s * 1e9);
    EndpointInfo e;
    bool readers_reliable = false;
    bool found = false;
    while (!found && runtime::monotonic_ns() < deadline && !tool.node().executor().stopping()) {
      found = tool.discovery().endpoint_for(a.topic, e, readers_reliable) ||
              tool.discovery().endpoint_for(prefixed, e, readers_reliable);
      if (!found) tool.node().executor().spin_for(50'000'000);
    }
    if (!found) {
      std::cerr << "efctl pub: '" << a.topic << "' is not an EdgeFlight topic and nothing on domain "
                << tool.node().options().domain_id << " uses it (nor '" << prefixed << "') after " << a.wait_s
                << " s: give the full name of a topic in use, or --type\n";
      return 1;
    }
    topic = e.topic;
    if (type.empty()) {
      type = resolve_type(e.type);
      if (type.empty()) {
        std::cerr << "efctl pub: '" << topic << "' carries " << e.type << ", which is not an EdgeFlight type\n";
        return 1;
      }
      if (!prepare(type, a.value, sample)) return kExitBadValue;
    }
    wire_type = e.type;
    if (e.writer ? e.reliable : readers_reliable) qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    if (e.writer && e.transient_local) qos.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  }
  const auto* known = runtime::find_known_type(intro::TypeRegistry::normalize_name(wire_type));
  auto& pub = tool.node().advertise_raw(topic, wire_type, known != nullptr ? known->max_serialized_bytes : 1u << 20, qos);

  const std::uint64_t deadline = runtime::monotonic_ns() + static_cast<std::uint64_t>(a.wait_s * 1e9);
  while (pub.matched() == 0 && runtime::monotonic_ns() < deadline && !tool.node().executor().stopping()) {
    tool.node().executor().spin_for(20'000'000);
  }
  if (pub.matched() == 0) {
    std::cerr << "efctl pub: no reader matched on '" << topic << "' [" << wire_type << "] after " << a.wait_s
              << " s on domain " << tool.node().options().domain_id << "\n";
    return 1;
  }
  // The writer sees the match before the reader has finished matching the writer.
  tool.node().executor().spin_for(300'000'000);

  const std::uint64_t period_ns = static_cast<std::uint64_t>(1e9 / a.rate_hz);
  const std::uint64_t base_seq = sample.count_seq ? 1 : field(sample.value, "seq") != nullptr ? field(sample.value, "seq")->u : 0;
  std::uint64_t next_ns = runtime::monotonic_ns();
  runtime::RawSample raw;
  std::string error;
  int sent = 0, failed = 0;
  for (std::uint64_t k = 0; a.count == 0 || k < static_cast<std::uint64_t>(a.count); ++k) {
    if (k > 0) {
      next_ns += period_ns;
      const std::uint64_t now = runtime::monotonic_ns();
      if (next_ns > now) tool.node().executor().spin_for(next_ns - now);
    }
    if (tool.node().executor().stopping()) break;
    intro::Value v = sample.value;
    if (sample.fill_stamp) field(v, "stamp_ns")->u = runtime::realtime_ns();
    if (intro::Value* seq = field(v, "seq"); seq != nullptr && (sample.count_seq || k > 0)) seq->u = base_seq + k;
    if (!intro::encode_cdr(intro::builtin_registry(), type, v, raw.bytes, error)) {
      std::cerr << "efctl pub: " << error << "\n";  // a value that passed the checks always encodes
      return 1;
    }
    if (pub.publish(raw)) {
      ++sent;
      if (!a.quiet) std::cout << "published #" << sent << " on " << topic << ": " << intro::to_json(v) << "\n" << std::flush;
    } else {
      ++failed;
    }
  }
  // Reliable readers get the last sample before the writer goes away.
  pub.writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  if (failed > 0) std::cerr << "efctl pub: " << failed << " of " << sent + failed << " writes failed\n";
  return failed > 0 ? 1 : 0;
}

}  // namespace

void add_pub_command(CLI::App& app) {
  auto a = std::make_shared<PubArgs>();
  auto* c = add_tool_subcommand(
      app, "pub",
      "publish samples of any EdgeFlight type from YAML or JSON\n"
      "  The value is checked field by field against the type's IDL (exit 2 naming the field);\n"
      "  fields not given are zero / empty / the enum's first name, except: stamp_ns (when the type\n"
      "  has it) is the current time of each sample, and seq counts 1, 2, ... (a given seq counts\n"
      "  on from its value). Commands obey the controller's authority rules: set `issuer`.\n"
      "  e.g. efctl pub ground/velocity_reference '{v_B_m_s: [0.5, 0, 0], ttl_s: 1, issuer: gs1}' --rate 5 --count 10",
      a->common);
  c->add_option("topic", a->topic, "topic name, with or without the vehicle prefix (its type comes from it)")
      ->required();
  c->add_option("value", a->value, "the sample as YAML or JSON, e.g. '{kind: CMD_HOVER, issuer: gs1}'")
      ->capture_default_str();
  c->add_option("--type", a->type, "type name (e.g. VelocityReference) for a topic whose name does not say it");
  c->add_option("--rate", a->rate_hz, "samples per second when --count is not 1")->capture_default_str()
      ->check(CLI::Range(0.001, 10000.0));
  c->add_option("--count,-n", a->count, "samples to publish (0 = until Ctrl-C)")->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->add_option("--wait", a->wait_s, "seconds to wait for a matched reader")->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  c->add_flag("--quiet,-q", a->quiet, "do not print each sample sent");
  c->final_callback([a] { exit_status() = recording::run_logged(a->common, "pub", [a] { return run_pub(*a); }); });
}

}  // namespace edgeflight::efctl
