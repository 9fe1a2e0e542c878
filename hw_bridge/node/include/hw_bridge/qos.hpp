#pragma once
// Writer QoS for the bridge's high-rate small streams (IMU, ground truth).
#include "runtime/node.hpp"
#include "runtime/qos.hpp"

namespace edgeflight::hw_bridge {

// The sensor preset (or its XML profile) with a history of at least `depth` samples. With
// data-sharing a reader takes samples straight from the writer's history, so keep-last 5 at
// 500 Hz would lose whatever a reader has not taken within 10 ms; 100 samples are 0.2 s.
inline eprosima::fastdds::dds::DataWriterQos deep_sensor_writer(rt::Node& node, int depth = 100) {
  auto q = rt::writer_qos(rt::QosPreset::kSensor, node.dds_publisher());
  if (q.history().depth < depth) q.history().depth = depth;
  return q;
}

}  // namespace edgeflight::hw_bridge
