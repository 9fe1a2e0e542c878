#pragma once
// Writer QoS for the bridge's high-rate small streams (IMU, ground truth).
#include "edgeflight/runtime/node.hpp"
#include "edgeflight/runtime/qos.hpp"

namespace edgeflight::hw_bridge {

// The sensor preset (or its XML profile) with a history of at least `depth` samples (see
// runtime::kDeepSensorDepth).
inline eprosima::fastdds::dds::DataWriterQos deep_sensor_writer(runtime::Node& node, int depth = runtime::kDeepSensorDepth) {
  auto q = runtime::writer_qos(runtime::QosPreset::kSensor, node.dds_publisher());
  if (q.history().depth < depth) q.history().depth = depth;
  return q;
}

}  // namespace edgeflight::hw_bridge
