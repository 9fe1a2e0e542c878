#pragma once
// controller_service's DDS adapter around controller::Controller.
//
// Inputs:  <vehicle>/edgeflow/flow (sensor)              EdgeFlowResult, with the body rotation over
//                                                        its horizons (de-rotation input)
//          <vehicle>/hw/imu (sensor)                     ImuSample, for IMU liveness only
//          <vehicle>/ground/velocity_reference (command) VelocityReference (TTL from its stamp)
//          <vehicle>/ground/command (command)            Command (acknowledged in the status: issuer,
//                                                        seq, result, reason); only the control
//                                                        holder's commands and references are obeyed
// Outputs: <vehicle>/control/velocity (sensor)           VelocityEstimate, one per processed flow result
//          <vehicle>/control/attitude_setpoint (command) at once on every accepted flow result
//                                                        (before the estimate) and at
//                                                        setpoint_rate_hz, so failsafes act when
//                                                        the flow stops
//          <vehicle>/control/status (state)              at status_rate_hz and on every change of
//                                                        mode, reason or acknowledged command
// Outputs carry the frame stamp they came from (source_stamp_ns). Ages and TTLs use the
// monotonic clock of this process; a reference's / command's transit age is its stamp against
// this host's realtime clock. Rejected inputs are counted in the heartbeat (dropped /
// malformed) and logged at most once a second per kind.
#include <cstdint>

#include "AttitudeSetpoint.h"
#include "Command.h"
#include "ControllerStatus.h"
#include "EdgeFlowResult.h"
#include "ImuSample.h"
#include "VelocityEstimate.h"
#include "VelocityReference.h"
#include "edgeflight/controller/controller.hpp"
#include "edgeflight/config/param.hpp"
#include "edgeflight/runtime/logging.hpp"
#include "edgeflight/runtime/node.hpp"

namespace edgeflight::controller_node {

struct NodeConfig {
  double setpoint_rate_hz = 50.0;  // fixed-rate set-points (in addition to one per flow result)
  double status_rate_hz = 10.0;

  template <class V>
  void visit(V& v) {
    v("setpoint_rate_hz", setpoint_rate_hz, {.unit = "Hz", .min = 1.0, .max = 1000.0, .doc = "fixed-rate set-points, besides one per flow result"});
    v("status_rate_hz", status_rate_hz, {.unit = "Hz", .min = 0.1, .max = 100.0, .doc = "status publication rate (and on every change)"});
  }
  void validate() const { config::validate(*this); }
  bool operator==(const NodeConfig&) const = default;
};

// Everything controller_service reads from its --config file: the core's sections and the
// node's, all under `controller:` (controller.camera.*, controller.estimator.*,
// controller.guidance.*, controller.modes.*, controller.node.*).
struct ServiceConfig {
  controller::ControllerConfig core;
  NodeConfig node;

  template <class V>
  void visit(V& v) {
    v.group("controller", [&] {
      core.visit(v);
      v.section("node", node);
    });
  }
  bool operator==(const ServiceConfig&) const = default;
};

class ControllerNode {
 public:
  // Subscribes, advertises and starts the timers on `node` (callbacks run in node.spin()).
  ControllerNode(runtime::Node& node, const controller::ControllerConfig& core, const NodeConfig& config);

  void on_flow(const msg::EdgeFlowResult& m, const runtime::SampleMeta& meta);
  void on_imu(const msg::ImuSample& m, const runtime::SampleMeta& meta);
  void on_reference(const msg::VelocityReference& m, const runtime::SampleMeta& meta);
  void on_command(const msg::Command& m, const runtime::SampleMeta& meta);

  const controller::Controller& core() const { return core_; }

 private:
  void count(controller::InputStatus s, const char* what, runtime::RateLimitedLog& log, std::uint64_t now_ns);
  bool publish_estimate_if_new();  // velocity + set-point when the core produced an estimate
  void publish_velocity();
  void step_and_publish(std::uint64_t now_ns);
  void publish_status(std::uint64_t now_ns);
  void publish_status_if_changed(std::uint64_t now_ns);
  void update_node_state();
  std::uint64_t commands_handled() const;

  runtime::Node& node_;
  NodeConfig config_;
  controller::Controller core_;
  runtime::Publisher<msg::VelocityEstimate>& velocity_pub_;
  runtime::Publisher<msg::AttitudeSetpoint>& setpoint_pub_;
  runtime::Publisher<msg::ControllerStatus>& status_pub_;
  msg::VelocityEstimate velocity_msg_;
  msg::AttitudeSetpoint setpoint_msg_;
  msg::ControllerStatus status_msg_;
  std::uint32_t velocity_seq_ = 0, setpoint_seq_ = 0, status_seq_ = 0;
  runtime::RateLimitedLog flow_log_, imu_log_, reference_log_, command_log_;
  runtime::Subscription<msg::ImuSample>* imu_sub_ = nullptr;
  // What the last published status said, to publish on change.
  controller::Mode published_mode_ = controller::Mode::kDisarmed;
  controller::FailsafeReason published_reason_ = controller::FailsafeReason::kNone;
  std::uint64_t published_commands_ = 0;  // commands_handled() at the last status
  std::string published_holder_;
  std::uint64_t published_refused_cmd_ = 0, published_refused_ref_ = 0;
  bool published_any_ = false;
  std::uint64_t published_estimates_ = 0;
};

}  // namespace edgeflight::controller_node
