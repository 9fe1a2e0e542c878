#pragma once
// edgeflow_service's DDS adapter: StereoFrame + ImuSample in, EdgeFlowResult out.
//
// Inputs:  <vehicle>/hw/stereo_frame (sensor), <vehicle>/hw/imu (sensor)
// Output:  <vehicle>/edgeflow/flow (sensor), stamped with the frame's stamp and seq, with the
//          body rotation over each axis's horizon (gyro integrated from the stamp of the frame
//          that axis was compared with to this frame's stamp) and the mean rate over the last
//          frame interval: de-rotation is computed here once, the controller only applies it.
// Rejects (counted in the heartbeat, logged at most once a second): malformed frames (data
// length != width*height, zero or oversized dimensions), non-increasing frame stamps, non-finite
// or out-of-order IMU samples. A size change resets the core (logged).
#include <array>
#include <optional>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "AttitudeSetpoint.h"
#include "EdgeFlowResult.h"
#include "ImuSample.h"
#include "StereoFrame.h"
#include "edgeflight/edgeflow/edgeflow.hpp"
#include "edgeflight/geometry/camera_model.hpp"
#include "edgeflight/geometry/gyro_integrator.hpp"
#include "edgeflight/config/param.hpp"
#include "edgeflight/geometry/horizon_rotation.hpp"
#include "edgeflight/runtime/logging.hpp"
#include "edgeflight/runtime/node.hpp"

namespace edgeflight::edgeflow_node {

// The search centre and the published rotation come from one gyro integration and one camera
// model, so the rotation EdgeFlow centres on is exactly the rotation the controller removes.
struct NodeConfig {
  bool use_gyro = true;                    // centre the search on the gyro-predicted rotation shift
                                           // (the rotation is published either way)
  int imu_queue_depth = runtime::kDeepSensorDepth;  // IMU samples the reader may queue (stalls, frames waiting)
  geometry::CameraConfig camera;         // mounting R_BC and FOV (width/height follow the frames)
  // Frames wait for the IMU samples up to their stamp for gyro.max_wait_s (stalls discounted), at
  // most max_waiting_frames deep: the pipeline's only wait for the IMU. Longer than the 0.03 s
  // default: a computer that holds one core off for 0.1 s (seen on shared VMs) would otherwise
  // give up on samples already on their way, and the search offset and the published rotation
  // would depend on the machine's hiccups, not on the inputs.
  geometry::GyroConfig gyro = [] {
    geometry::GyroConfig g;
    g.max_wait_s = 0.2;
    return g;
  }();
  int max_waiting_frames = 4;  // each holds a copy of a frame of the largest size (2 x 640 x 480 B)

  template <class V>
  void visit(V& v) {
    v("use_gyro", use_gyro, {.doc = "centre the search on the gyro-predicted rotation shift"});
    v("imu_queue_depth", imu_queue_depth, {.unit = "samples", .min = 1, .max = 10000, .doc = "IMU samples the reader may queue"});
    v("max_waiting_frames", max_waiting_frames, {.unit = "frames", .min = 1, .max = 16, .doc = "frames waiting for the IMU to cover their stamp"});
    v.section("camera", camera);
    v.section("gyro", gyro);
  }
  void validate() const { config::validate(*this); }
  bool operator==(const NodeConfig&) const = default;
};

// The core's defaults, except that the service accepts any frame size a StereoFrame can carry
// (640x480): the core's own default is sized for the 128x96 reference camera.
edgeflow::Config service_core_config();

// Everything edgeflow_service reads from its --config file: `node:` (node.use_gyro,
// node.camera.*, node.gyro.*, ...) and the core's keys under `edgeflow:`.
struct ServiceConfig {
  NodeConfig node;
  edgeflow::Config edgeflow = service_core_config();

  template <class V>
  void visit(V& v) {
    v.section("node", node);
    v.section("edgeflow", edgeflow);
  }
  bool operator==(const ServiceConfig&) const = default;
};

struct NodeStats {
  std::uint64_t frames = 0;
  std::uint64_t published = 0;
  std::uint64_t malformed = 0;
  std::uint64_t bad_stamp = 0;
  std::uint64_t size_changes = 0;
  std::uint64_t imu_rejected = 0;
  std::uint64_t no_gyro_offset = 0;  // frames processed without a rotation offset
  std::uint64_t no_rotation = 0;     // results published with rotation_valid false
  std::uint64_t imu_late = 0;        // frames that stopped waiting for the IMU (gyro.max_wait_s)
};

class EdgeFlowNode {
 public:
  EdgeFlowNode(runtime::Node& node, const NodeConfig& config, const edgeflow::Config& core);

  void on_frame(const msg::StereoFrame& f, const runtime::SampleMeta& meta);
  void on_imu(const msg::ImuSample& s, const runtime::SampleMeta& meta);
  const NodeStats& stats() const { return stats_; }
  std::string summary() const;  // the counters, as in the heartbeat detail

 private:
  // Reasons a frame is malformed; each has its own log limiter so one flood does not hide another.
  enum class Malformed : std::uint8_t { kNone, kTooSmall, kTooLarge, kLength, kCount };
  Malformed check(const msg::StereoFrame& f, std::string& why) const;
  void process(const msg::StereoFrame& f);
  // Processes waiting frames, oldest first, that the gyro covers or that waited long enough; with
  // make_room also the oldest when the queue is full.
  void release_pending(std::uint64_t now_ns, bool make_room);
  // Only while a frame waits do IMU samples wake the executor and the wait timer tick; otherwise
  // the samples are read when the next frame arrives (500 fewer wake-ups a second each).
  void arm_wait(bool waiting);
  void heartbeat_state(runtime::NodeState& state, std::string& detail);  // the node's StateSource
  // Body rotation over each axis's horizon and the last interval into out_ (rotation_valid false
  // when the gyro does not cover them); the current frame is the newest in stamps_.
  void fill_rotation(const edgeflow::FlowResult& r);

  static constexpr std::uint64_t kWaitTickNs = 2'000'000;  // looks at a waiting frame

  runtime::Node& node_;
  NodeConfig config_;
  edgeflow::EdgeFlow core_;
  geometry::GyroIntegrator gyro_;
  geometry::CameraModel camera_;  // rebuilt when the frame size changes
  // Stamps of the frames the core's history holds (horizon_max + 1, the core's own ring size):
  // the horizons the core reports count back in it.
  geometry::FrameStamps stamps_;
  runtime::Publisher<msg::EdgeFlowResult>& pub_;
  runtime::Subscription<msg::ImuSample>* imu_sub_ = nullptr;
  runtime::Executor::TimerId wait_timer_ = 0;
  bool wait_armed_ = true;
  msg::EdgeFlowResult out_;
  NodeStats stats_;
  std::array<runtime::RateLimitedLog, static_cast<std::size_t>(Malformed::kCount)> malformed_log_;
  runtime::RateLimitedLog stamp_log_;
  runtime::RateLimitedLog imu_log_;
  runtime::RateLimitedLog rotation_log_;
  std::uint64_t last_frame_stamp_ns_ = 0;  // last frame given to the core
  bool have_frame_ = false;
  std::uint64_t last_accepted_stamp_ns_ = 0;  // last frame that passed the checks (maybe pending)
  bool have_accepted_ = false;
  struct Pending {
    msg::StereoFrame frame;         // capacity reserved at construction
    geometry::CoverageWait wait;  // how long it has waited, stalls discounted
  };
  std::vector<Pending> pending_;  // frames waiting for the IMU, a ring in arrival order (fixed size)
  Pending& slot(int i) { return pending_[static_cast<std::size_t>((pending_head_ + i) % static_cast<int>(pending_.size()))]; }
  int pending_head_ = 0;
  int pending_count_ = 0;
  int width_ = 0;
  int height_ = 0;
  std::uint32_t seq_ = 0;
  std::uint64_t last_bad_count_ = 0;
  std::uint64_t last_bad_ns_ = 0;
};

}  // namespace edgeflight::edgeflow_node
