#pragma once
// QoS of the test and benchmark StereoFrame streams: the sensor preset, or with `reliable`
// reliable keep-all (every frame must arrive: byte-exact checks, sustained throughput).
// Header-only: only the users that link ef_runtime include it.
#include "edgeflight/runtime/qos.hpp"

namespace edgeflight::testsupport {

// Size of each camera in the test and benchmark frame streams: the stereo board's.
inline constexpr int kFrameWidthPx = 128;
inline constexpr int kFrameHeightPx = 96;

inline eprosima::fastdds::dds::DataWriterQos frame_writer_qos(bool reliable) {
  namespace fdds = eprosima::fastdds::dds;
  auto q = runtime::builtin_writer_qos(runtime::QosPreset::kSensor);
  if (reliable) {
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = 50;
  }
  return q;
}

inline eprosima::fastdds::dds::DataReaderQos frame_reader_qos(bool reliable) {
  namespace fdds = eprosima::fastdds::dds;
  auto q = runtime::builtin_reader_qos(runtime::QosPreset::kSensor);
  if (reliable) {
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = 50;
  }
  return q;
}

}  // namespace edgeflight::testsupport
