#include "edgeflight/console_node/console_node.hpp"

#include <spdlog/spdlog.h>

#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/topics.hpp"

namespace edgeflight::console {

namespace {

FlightMode mode_of(msg::FlightMode m) {
  switch (m) {
    case msg::MODE_DISARMED: return FlightMode::kDisarmed;
    case msg::MODE_ARMED: return FlightMode::kArmed;
    case msg::MODE_VELOCITY: return FlightMode::kVelocity;
    case msg::MODE_HOVER: return FlightMode::kHover;
    case msg::MODE_LANDING: return FlightMode::kLanding;
    case msg::MODE_FAILSAFE: return FlightMode::kFailsafe;
  }
  return FlightMode::kUnknown;
}

FailsafeReason reason_of(msg::FailsafeReason r) {
  switch (r) {
    case msg::FAILSAFE_NONE: return FailsafeReason::kNone;
    case msg::FAILSAFE_FLOW_STALE: return FailsafeReason::kFlowStale;
    case msg::FAILSAFE_IMU_STALE: return FailsafeReason::kImuStale;
    case msg::FAILSAFE_REFERENCE_STALE: return FailsafeReason::kReferenceStale;
    case msg::FAILSAFE_LOW_QUALITY: return FailsafeReason::kLowQuality;
    case msg::FAILSAFE_HEIGHT_INVALID: return FailsafeReason::kHeightInvalid;
    case msg::FAILSAFE_COMMANDED: return FailsafeReason::kCommanded;
    case msg::FAILSAFE_LINK_LOST: return FailsafeReason::kLinkLost;
  }
  return FailsafeReason::kUnknown;
}

NodeState state_of(msg::NodeState s) {
  switch (s) {
    case msg::NODE_STARTING: return NodeState::kStarting;
    case msg::NODE_ACTIVE: return NodeState::kActive;
    case msg::NODE_DEGRADED: return NodeState::kDegraded;
    case msg::NODE_STOPPING: return NodeState::kStopping;
  }
  return NodeState::kUnknown;
}

}  // namespace

HeartbeatSample from_msg(const msg::Heartbeat& m) {
  HeartbeatSample s;
  s.vehicle = m.vehicle().to_string();
  s.node = m.node().to_string();
  s.host = m.host().to_string();
  s.pid = m.pid();
  s.state = state_of(m.state());
  s.uptime_s = m.uptime_s();
  s.received = m.received();
  s.dropped = m.dropped();
  s.malformed = m.malformed();
  s.detail = m.detail().to_string();
  return s;
}

StatusSample from_msg(const msg::ControllerStatus& m) {
  StatusSample s;
  s.seq = m.seq();
  s.mode = mode_of(m.mode());
  s.failsafe = reason_of(m.failsafe_reason());
  s.flow_age_s = m.flow_age_s();
  s.imu_age_s = m.imu_age_s();
  s.reference_age_s = m.reference_age_s();
  s.last_command_seq = m.last_command_seq();
  s.last_command_issuer = m.last_command_issuer().to_string();
  switch (m.last_command_result()) {
    case msg::RESULT_ACCEPTED: s.last_command_result = CommandResult::kAccepted; break;
    case msg::RESULT_NOT_ALLOWED: s.last_command_result = CommandResult::kNotAllowed; break;
    case msg::RESULT_UNHEALTHY: s.last_command_result = CommandResult::kUnhealthy; break;
    case msg::RESULT_INVALID: s.last_command_result = CommandResult::kInvalid; break;
    case msg::RESULT_NOT_HOLDER: s.last_command_result = CommandResult::kNotHolder; break;
    default: s.last_command_result = CommandResult::kUnknown; break;
  }
  s.last_command_reason = m.last_command_reason().to_string();
  s.control_holder = m.control_holder().to_string();
  s.commands_refused = m.commands_refused();
  s.references_refused = m.references_refused();
  for (int i = 0; i < 3; ++i) s.v_ref_B_m_s[i] = m.v_ref_B_m_s()[static_cast<std::size_t>(i)];
  return s;
}

VelocitySample from_msg(const msg::VelocityEstimate& m) {
  VelocitySample s;
  s.seq = m.seq();
  for (int i = 0; i < 3; ++i) s.v_B_m_s[i] = m.v_B_m_s()[static_cast<std::size_t>(i)];
  s.height_m = m.height_m();
  s.quality = m.quality();
  s.valid = m.valid();
  return s;
}

TruthSample from_msg(const msg::GroundTruth& m) {
  TruthSample s;
  for (int i = 0; i < 3; ++i) s.v_B_m_s[i] = m.v_B_m_s()[static_cast<std::size_t>(i)];
  s.height_m = m.height_m();
  s.velocity_valid = m.velocity_valid();
  return s;
}

FlowSample from_msg(const msg::EdgeFlowResult& m) {
  FlowSample s;
  s.height_m = m.height_m();
  s.height_valid = m.height_valid();
  s.quality_x = m.quality_x();
  s.quality_y = m.quality_y();
  s.horizon_x = m.horizon_x();
  s.horizon_y = m.horizon_y();
  return s;
}

msg::CommandKind to_msg(CommandKind k) {
  switch (k) {
    case CommandKind::kArm: return msg::CMD_ARM;
    case CommandKind::kDisarm: return msg::CMD_DISARM;
    case CommandKind::kEngage: return msg::CMD_ENGAGE;
    case CommandKind::kHover: return msg::CMD_HOVER;
    case CommandKind::kLand: return msg::CMD_LAND;
    case CommandKind::kTakeControl: return msg::CMD_TAKE_CONTROL;
    case CommandKind::kKill: return msg::CMD_KILL;
  }
  return msg::CMD_HOVER;
}

ConsoleNode::ConsoleNode(runtime::Node& node, Console& console, std::string issuer)
    : node_(node), console_(console), issuer_(std::move(issuer)) {
  node_.subscribe<msg::Heartbeat>(std::string(runtime::topic::kHeartbeat), runtime::QosPreset::kState,
                                  [this](const msg::Heartbeat& m, const runtime::SampleMeta&) {
    try {
      runtime::validate_vehicle_name(m.vehicle().to_string());
    } catch (const std::invalid_argument&) {
      ++node_.counters().malformed;  // a name we could not build topics from
      return;
    }
    ++node_.counters().received;
    if (console_.on_heartbeat(from_msg(m), runtime::monotonic_ns())) attach(m.vehicle().to_string());
  });
  for (const VehicleState* v : console_.fleet().vehicles()) attach(v->name);
}

void ConsoleNode::attach(const std::string& vehicle) {
  if (vehicles_.count(vehicle) != 0) return;
  auto count = [this] { ++node_.counters().received; };
  node_.subscribe<msg::ControllerStatus>(runtime::vehicle_topic(vehicle, runtime::topic::kControllerStatus), runtime::QosPreset::kState,
                                         [this, vehicle, count](const msg::ControllerStatus& m, const runtime::SampleMeta&) {
    count();
    console_.on_status(vehicle, from_msg(m), runtime::monotonic_ns());
  });
  node_.subscribe<msg::VelocityEstimate>(runtime::vehicle_topic(vehicle, runtime::topic::kVelocity), runtime::QosPreset::kSensor,
                                         [this, vehicle, count](const msg::VelocityEstimate& m, const runtime::SampleMeta&) {
    count();
    console_.on_velocity(vehicle, from_msg(m), runtime::monotonic_ns());
  });
  node_.subscribe<msg::EdgeFlowResult>(runtime::vehicle_topic(vehicle, runtime::topic::kFlow), runtime::QosPreset::kSensor,
                                       [this, vehicle, count](const msg::EdgeFlowResult& m, const runtime::SampleMeta&) {
    count();
    console_.on_flow(vehicle, from_msg(m), runtime::monotonic_ns());
  });
  node_.subscribe<msg::GroundTruth>(runtime::vehicle_topic(vehicle, runtime::topic::kGroundTruth), runtime::QosPreset::kSensor,
                                    [this, vehicle, count](const msg::GroundTruth& m, const runtime::SampleMeta&) {
    count();
    console_.on_truth(vehicle, from_msg(m), runtime::monotonic_ns());
  });
  Endpoints e;
  e.command = &node_.advertise<msg::Command>(runtime::vehicle_topic(vehicle, runtime::topic::kCommand), runtime::QosPreset::kCommand);
  e.reference = &node_.advertise<msg::VelocityReference>(runtime::vehicle_topic(vehicle, runtime::topic::kVelocityReference),
                                                         runtime::QosPreset::kCommand);
  vehicles_.emplace(vehicle, e);
  spdlog::info("attached to vehicle {}", vehicle);
}

void ConsoleNode::publish(const Outbox& out) {
  for (const OutCommand& c : out.commands) {
    auto it = vehicles_.find(c.vehicle);
    if (it == vehicles_.end()) continue;
    Endpoints& e = it->second;
    if (c.attempt == 1 || e.inflight_seq != c.seq) {
      e.inflight_seq = c.seq;
      e.inflight_stamp_ns = runtime::realtime_ns();
    }
    command_msg_.stamp_ns(e.inflight_stamp_ns);
    command_msg_.seq(c.seq);
    command_msg_.kind(to_msg(c.kind));
    command_msg_.issuer(issuer_);
    if (e.command->publish(command_msg_)) {
      ++commands_published_;
    } else {
      ++publish_failures_;
    }
  }
  for (const OutReference& r : out.references) {
    auto it = vehicles_.find(r.vehicle);
    if (it == vehicles_.end()) continue;
    reference_msg_.stamp_ns(runtime::realtime_ns());
    reference_msg_.seq(r.seq);
    reference_msg_.v_B_m_s(std::array<double, 3>{r.vx_m_s, r.vy_m_s, 0.0});
    reference_msg_.ttl_s(r.ttl_s);
    reference_msg_.issuer(issuer_);
    if (it->second.reference->publish(reference_msg_)) {
      ++references_published_;
    } else {
      ++publish_failures_;
    }
  }
}

void ConsoleNode::update_matched() {
  for (const auto& [vehicle, e] : vehicles_) {
    console_.set_matched(vehicle, e.command->matched() > 0 && e.reference->matched() > 0);
  }
}

}  // namespace edgeflight::console
