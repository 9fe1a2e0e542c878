#pragma once
// edgeflow_service's DDS adapter: StereoFrame + ImuSample in, EdgeFlowResult out.
//
// Inputs:  <vehicle>/hw/stereo_frame (sensor), <vehicle>/hw/imu (sensor)
// Output:  <vehicle>/edgeflow/flow (sensor), stamped with the frame's stamp and seq
// Rejects (counted in the heartbeat, logged at most once a second): malformed frames (data
// length != width*height, zero or oversized dimensions), non-increasing frame stamps, non-finite
// or out-of-order IMU samples. A size change resets the core (logged).
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "AttitudeSetpoint.h"
#include "EdgeFlowResult.h"
#include "ImuSample.h"
#include "StereoFrame.h"
#include "edgeflow/edgeflow.hpp"
#include "edgeflow_node/gyro_shift.hpp"
#include "runtime/config.hpp"
#include "runtime/logging.hpp"
#include "runtime/node.hpp"

namespace edgeflight::edgeflow_node {

struct NodeConfig {
  bool use_gyro = true;                    // centre the search on the gyro-predicted rotation shift
  double max_imu_gap_s = 0.05;             // larger gaps between IMU samples -> no offset for that frame
  int imu_queue_depth = 100;               // IMU samples the reader may queue while a frame is processed
  // Mounting of the camera in the body, roll/pitch/yaw (ZYX) of C in B; the default is the
  // simulator's: image +x = body right, image +y = body backward, optical axis = body down.
  std::array<double, 3> mount_rpy_rad{0.0, 0.0, 1.5707963267948966};
  std::size_t imu_buffer = 2048;           // IMU samples kept (4 s at 500 Hz)

  void validate() const;
};

// The core's defaults, except that the service accepts any frame size a StereoFrame can carry
// (640x480): the core's own default is sized for the 128x96 reference camera.
edgeflow::Config service_core_config();

// Reads `node.*` keys into `c` and the core's keys (`edgeflow.*`) into `core`.
void load_config(rt::YamlOverrides& y, NodeConfig& c, edgeflow::Config& core);

struct NodeStats {
  std::uint64_t frames = 0;
  std::uint64_t published = 0;
  std::uint64_t malformed = 0;
  std::uint64_t bad_stamp = 0;
  std::uint64_t size_changes = 0;
  std::uint64_t imu_rejected = 0;
  std::uint64_t no_gyro_offset = 0;  // frames processed without a rotation offset
};

class EdgeFlowNode {
 public:
  EdgeFlowNode(rt::Node& node, const NodeConfig& config, const edgeflow::Config& core);

  void on_frame(const msg::StereoFrame& f, const rt::SampleMeta& meta);
  void on_imu(const msg::ImuSample& s, const rt::SampleMeta& meta);
  const NodeStats& stats() const { return stats_; }

 private:
  // Reasons a frame is malformed; each has its own log limiter so one flood does not hide another.
  enum class Malformed : std::uint8_t { kNone, kTooSmall, kTooLarge, kLength, kCount };
  Malformed check(const msg::StereoFrame& f, std::string& why) const;
  void update_detail();

  rt::Node& node_;
  NodeConfig config_;
  edgeflow::EdgeFlow core_;
  GyroShift gyro_;
  Eigen::Matrix3d R_BC_;
  rt::Publisher<msg::EdgeFlowResult>& pub_;
  msg::EdgeFlowResult out_;
  NodeStats stats_;
  std::array<rt::RateLimitedLog, static_cast<std::size_t>(Malformed::kCount)> malformed_log_;
  rt::RateLimitedLog stamp_log_;
  rt::RateLimitedLog imu_log_;
  std::uint64_t last_frame_stamp_ns_ = 0;
  bool have_frame_ = false;
  int width_ = 0;
  int height_ = 0;
  std::uint32_t seq_ = 0;
  std::uint64_t last_bad_count_ = 0;
  std::uint64_t last_bad_ns_ = 0;
};

}  // namespace edgeflight::edgeflow_node
