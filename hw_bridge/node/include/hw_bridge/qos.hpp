#pragma once
// Writer QoS for the bridge's high-rate small streams (IMU, ground truth).
#include "runtime/node.hpp"
#include "runtime/qos.hpp"

namespace edgeflight::hw_bridge {

// The sensor preset (or its XML profile) with a history of at least `depth` samples (see
// rt::kDeepSensorDepth).
inline eprosima::fastdds::dds::DataWriterQos deep_sensor_writer(rt::Node& node, int depth = rt::kDeepSensorDepth) {
  auto q = rt::writer_qos(rt::QosPreset::kSensor, node.dds_publisher());
  if (q.history().depth < depth) q.history().depth = depth;
  return q;
}

}  // namespace edgeflight::hw_bridge
