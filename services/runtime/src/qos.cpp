#include "edgeflight/runtime/qos.hpp"

#include <stdexcept>
#include <string>

namespace edgeflight::runtime {

namespace dds = eprosima::fastdds::dds;

std::string_view preset_name(QosPreset preset) {
  switch (preset) {
    case QosPreset::kSensor: return "sensor";
    case QosPreset::kCommand: return "command";
    case QosPreset::kState: return "state";
  }
  return "sensor";
}

QosPreset parse_preset(std::string_view name) {
  for (auto p : {QosPreset::kSensor, QosPreset::kCommand, QosPreset::kState}) {
    if (preset_name(p) == name) return p;
  }
  throw std::invalid_argument("QoS preset '" + std::string(name) + "' is not one of sensor|command|state");
}

namespace {
template <typename Qos>
void apply(QosPreset preset, Qos& q) {
  switch (preset) {
    case QosPreset::kSensor:
      q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 5;
      break;
    case QosPreset::kCommand:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      break;
    case QosPreset::kState:
      q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      break;
  }
  // Preallocated buffers that may grow: large frames never allocate per sample once warm.
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

template <typename Qos>
QosSummary summarize_any(const Qos& q) {
  QosSummary s;
  s.reliable = q.reliability().kind == dds::RELIABLE_RELIABILITY_QOS;
  s.transient_local = q.durability().kind != dds::VOLATILE_DURABILITY_QOS;
  s.keep_all = q.history().kind == dds::KEEP_ALL_HISTORY_QOS;
  s.depth = q.history().depth;
  return s;
}
}  // namespace

dds::DataWriterQos builtin_writer_qos(QosPreset preset) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  apply(preset, q);
  if (preset != QosPreset::kSensor) {
    // Reliable writers must not block a control loop: give up quickly instead of stalling.
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 10'000'000);
  }
  return q;
}

dds::DataReaderQos builtin_reader_qos(QosPreset preset) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  apply(preset, q);
  return q;
}

dds::DataWriterQos writer_qos(QosPreset preset, dds::Publisher& publisher) {
  dds::DataWriterQos q;
  if (publisher.get_datawriter_qos_from_profile(std::string(preset_name(preset)), q) ==
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    return q;
  }
  return builtin_writer_qos(preset);
}

dds::DataReaderQos reader_qos(QosPreset preset, dds::Subscriber& subscriber) {
  dds::DataReaderQos q;
  if (subscriber.get_datareader_qos_from_profile(std::string(preset_name(preset)), q) ==
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    return q;
  }
  return builtin_reader_qos(preset);
}

QosSummary summarize(const dds::DataWriterQos& qos) { return summarize_any(qos); }
QosSummary summarize(const dds::DataReaderQos& qos) { return summarize_any(qos); }

}  // namespace edgeflight::runtime
