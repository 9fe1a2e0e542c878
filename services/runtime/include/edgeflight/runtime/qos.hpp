#pragma once
// Named QoS presets: one place that says how each kind of topic is delivered. An XML profile
// loaded by the node may override a preset by defining <data_writer>/<data_reader> profiles with
// the preset's name ("sensor", "command", "state").
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <string_view>

namespace edgeflight::runtime {

enum class QosPreset {
  kSensor,   // best-effort, keep-last 5, volatile: a late sample is worth less than a new one
  kCommand,  // reliable, keep-last 1, volatile: only the newest command matters, but it must arrive
  kState,    // reliable, keep-last 1, transient-local: late joiners get the current state
};

// History of the high-rate sensor streams (IMU, ground truth) on both ends. With data-sharing a
// reader takes samples straight from the writer's history, so the preset's keep-last 5 at 500 Hz
// loses whatever a reader has not taken within 10 ms; 500 samples are 1 s, longer than any stall
// seen on a loaded shared VM (about 0.2 s), and a few tens of kB.
inline constexpr int kDeepSensorDepth = 500;

std::string_view preset_name(QosPreset preset);
// Throws std::invalid_argument naming the text and the allowed names.
QosPreset parse_preset(std::string_view name);

// Built-in presets, without any XML override.
eprosima::fastdds::dds::DataWriterQos builtin_writer_qos(QosPreset preset);
eprosima::fastdds::dds::DataReaderQos builtin_reader_qos(QosPreset preset);

// The preset as the node will use it: the XML profile of the same name when one was loaded.
eprosima::fastdds::dds::DataWriterQos writer_qos(QosPreset preset,
                                                 eprosima::fastdds::dds::Publisher& publisher);
eprosima::fastdds::dds::DataReaderQos reader_qos(QosPreset preset,
                                                 eprosima::fastdds::dds::Subscriber& subscriber);

// Short description for logs, `efctl topics` and MCAP channel metadata.
struct QosSummary {
  bool reliable = false;
  bool transient_local = false;
  bool keep_all = false;
  int depth = 1;
};
QosSummary summarize(const eprosima::fastdds::dds::DataWriterQos& qos);
QosSummary summarize(const eprosima::fastdds::dds::DataReaderQos& qos);

}  // namespace edgeflight::runtime
