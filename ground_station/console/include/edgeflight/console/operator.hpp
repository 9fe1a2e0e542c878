#pragma once
// What the operator asks of one vehicle: the velocity reference (stepped within limits, re-sent
// periodically with a time-to-live so that a dead console lets the vehicle hover) and a queue of
// commands, each re-sent with the same seq until the vehicle's ControllerStatus acknowledges it.
// Commands go one at a time because the command topic keeps only the newest sample: two written
// back to back could overwrite each other before the vehicle takes them.
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "edgeflight/console/types.hpp"

#include "edgeflight/config/param.hpp"

namespace edgeflight::console {

struct OperatorConfig {
  double step_m_s = 0.1;           // one arrow press
  double max_vx_m_s = 0.5;         // |forward| reference limit
  double max_vy_m_s = 0.5;         // |sideways| reference limit
  double ttl_s = 0.5;              // VelocityReference.ttl_s
  double resend_period_s = 0.1;    // references re-sent at 10 Hz
  double confirm_timeout_s = 3.0;  // an unconfirmed arm/disarm/quit lapses after this
  double command_retry_s = 0.3;    // re-send an unacknowledged command after this
  int command_attempts = 5;        // then give up and say so
  template <class V>
  void visit(V& v) {
    v("step_m_s", step_m_s, {.unit = "m/s", .min = 0.01, .max = 1.0, .doc = "reference change per arrow press"});
    v("max_vx_m_s", max_vx_m_s, {.unit = "m/s", .min = 0, .max = 5.0, .doc = "|forward| reference limit"});
    v("max_vy_m_s", max_vy_m_s, {.unit = "m/s", .min = 0, .max = 5.0, .doc = "|sideways| reference limit"});
    v("ttl_s", ttl_s, {.unit = "s", .min = 0, .max = 10.0, .min_open = true, .doc = "VelocityReference time-to-live (--ttl overrides)"});
    v("resend_period_s", resend_period_s, {.unit = "s", .min = 0.01, .max = 1.0, .doc = "references re-sent at this period"});
    // A TTL shorter than the resend period would let every reference lapse before the next one.
    v.check("ttl_s", ttl_s, ttl_s > resend_period_s, "more than $resend_period_s");
    v("confirm_timeout_s", confirm_timeout_s, {.unit = "s", .min = 0.5, .max = 60, .doc = "an unconfirmed arm/disarm/quit lapses after this"});
    v("command_retry_s", command_retry_s, {.unit = "s", .min = 0.05, .max = 10, .doc = "re-send an unacknowledged command after this"});
    v("command_attempts", command_attempts, {.min = 1, .max = 100, .doc = "then give up and say so"});
  }
  void validate() const { config::validate(*this, "operator"); }  // ConfigError naming the key
  bool operator==(const OperatorConfig&) const = default;
};

struct Outbox {
  std::vector<OutCommand> commands;
  std::vector<OutReference> references;
  void clear() {
    commands.clear();
    references.clear();
  }
};

class VehicleControl {
 public:
  VehicleControl(std::string vehicle, const OperatorConfig& config);

  // Steps the reference by `dx`, `dy` steps (±1) and clamps it to the limits; sent at the next tick.
  void step(int dx, int dy);
  // Sets the reference, clamped to the limits; returns false when it had to clamp.
  bool set_reference(double vx_m_s, double vy_m_s);
  void stop() { set_reference(0.0, 0.0); }
  double vx_m_s() const { return vx_; }
  double vy_m_s() const { return vy_; }

  void queue_command(CommandKind kind);
  // From ControllerStatus.last_command_* when the issuer is this console: completes every queued
  // command up to `seq`; `result` / `reason` are what the vehicle made of command `seq`.
  void on_ack(std::uint32_t seq, CommandResult result = CommandResult::kAccepted, const std::string& reason = {});

  // Emits what is due at `now_ns`: the reference when it changed or a resend period passed (once
  // streaming), the head command when not yet sent or its retry time passed. Returns event text
  // (acknowledged / given up) through `events`.
  void tick(std::uint64_t now_ns, Outbox& out, std::vector<std::string>& events);
  // Emits the current reference now, whatever the resend schedule (and no command).
  void emit_reference(std::uint64_t now_ns, Outbox& out);

  // Streaming starts with the operator's first action for this vehicle and then never stops
  // while the console runs: the vehicle then always has a fresh reference or none at all.
  bool streaming() const { return streaming_; }
  bool idle() const { return queue_.empty() && !dirty_; }  // nothing waiting to go out
  std::size_t pending_commands() const { return queue_.size(); }
  std::uint32_t last_ack() const { return last_ack_; }
  std::uint32_t last_sent_seq() const { return last_sent_seq_; }
  std::uint64_t references_sent() const { return references_sent_; }
  std::uint64_t commands_failed() const { return failed_; }
  std::uint64_t commands_refused() const { return refused_; }  // acknowledged, but not accepted
  // The vehicle's answer to the last acknowledged command, e.g. "ACCEPTED" or "NOT_HOLDER: ...".
  const std::string& last_result() const { return last_result_text_; }
  const std::string& vehicle() const { return vehicle_; }
  const OperatorConfig& config() const { return config_; }

 private:
  struct Pending {
    CommandKind kind;
    std::uint32_t seq = 0;  // assigned at the first send, after any status has been seen
    int attempts = 0;
    std::uint64_t last_sent_ns = 0;
  };

  std::string vehicle_;
  OperatorConfig config_;
  double vx_ = 0.0;
  double vy_ = 0.0;
  bool dirty_ = false;
  bool streaming_ = false;
  std::uint64_t next_ref_ns_ = 0;
  std::uint32_t ref_seq_ = 0;
  std::uint64_t references_sent_ = 0;
  std::deque<Pending> queue_;
  std::uint32_t last_ack_ = 0;
  std::uint32_t last_sent_seq_ = 0;
  std::uint64_t failed_ = 0;
  std::uint64_t refused_ = 0;
  std::uint32_t result_seq_ = 0;  // the seq that result_ / reason_ belong to
  CommandResult result_ = CommandResult::kAccepted;
  std::string reason_;
  std::string last_result_text_;
};

}  // namespace edgeflight::console
