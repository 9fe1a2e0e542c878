#include "edgeflight/console/operator.hpp"

#include <algorithm>
#include <cmath>


namespace edgeflight::console {



VehicleControl::VehicleControl(std::string vehicle, const OperatorConfig& config)
    : vehicle_(std::move(vehicle)), config_(config) {
  config_.validate();
}

namespace {
// Repeated 0.1 steps must print as 0.3, not 0.30000000000000004, and compare equal to it.
double tidy(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;  // no "-0.00"
}
}  // namespace

void VehicleControl::step(int dx, int dy) {
  set_reference(vx_ + dx * config_.step_m_s, vy_ + dy * config_.step_m_s);
}

bool VehicleControl::set_reference(double vx_m_s, double vy_m_s) {
  streaming_ = true;
  dirty_ = true;
  if (!std::isfinite(vx_m_s) || !std::isfinite(vy_m_s)) {
    vx_ = 0.0;
    vy_ = 0.0;
    return false;
  }
  const double cx = std::clamp(vx_m_s, -config_.max_vx_m_s, config_.max_vx_m_s);
  const double cy = std::clamp(vy_m_s, -config_.max_vy_m_s, config_.max_vy_m_s);
  vx_ = tidy(cx);
  vy_ = tidy(cy);
  return cx == vx_m_s && cy == vy_m_s;
}

void VehicleControl::queue_command(CommandKind kind) {
  streaming_ = true;
  queue_.push_back(Pending{kind});
}

void VehicleControl::on_ack(std::uint32_t seq, CommandResult result, const std::string& reason) {
  last_ack_ = std::max(last_ack_, seq);
  if (seq == result_seq_ && result == result_ && reason == reason_) return;  // the same status again
  result_seq_ = seq;
  result_ = result;
  reason_ = reason;
}

void VehicleControl::tick(std::uint64_t now_ns, Outbox& out, std::vector<std::string>& events) {
  // Acknowledged commands leave the queue; the next one may go at once.
  while (!queue_.empty() && queue_.front().attempts > 0 && queue_.front().seq <= last_ack_) {
    const Pending& p = queue_.front();
    std::string text = vehicle_ + ": " + std::string(to_string(p.kind)) + " seq " + std::to_string(p.seq);
    if (p.seq == result_seq_ && result_ != CommandResult::kAccepted) {
      ++refused_;
      last_result_text_ = std::string(to_string(result_)) + (reason_.empty() ? "" : ": " + reason_);
      text += " refused (" + last_result_text_ + ")";
      if (result_ == CommandResult::kNotHolder) text += " - take control first (t)";
    } else {
      last_result_text_ = "ACCEPTED";
      text += " acknowledged";
    }
    events.push_back(std::move(text));
    queue_.pop_front();
  }
  const auto retry_ns = static_cast<std::uint64_t>(config_.command_retry_s * 1e9);
  while (!queue_.empty()) {
    Pending& p = queue_.front();
    if (p.attempts > 0 && now_ns - p.last_sent_ns < retry_ns) break;
    if (p.attempts >= config_.command_attempts) {
      ++failed_;
      events.push_back(vehicle_ + ": " + std::string(to_string(p.kind)) + " seq " + std::to_string(p.seq) +
                       " not acknowledged after " + std::to_string(p.attempts) +
                       " tries (lost, or rejected by the vehicle)");
      queue_.pop_front();
      continue;
    }
    if (p.attempts == 0) {
      // Numbered after the newest acknowledgement seen, so a restarted console never reuses
      // numbers a vehicle already took.
      p.seq = std::max(last_sent_seq_, last_ack_) + 1;
      last_sent_seq_ = p.seq;
    }
    ++p.attempts;
    p.last_sent_ns = now_ns;
    out.commands.push_back(OutCommand{vehicle_, p.seq, p.kind, p.attempts});
    break;
  }
  if (streaming_ && (dirty_ || now_ns >= next_ref_ns_)) emit_reference(now_ns, out);
}

void VehicleControl::emit_reference(std::uint64_t now_ns, Outbox& out) {
  out.references.push_back(OutReference{vehicle_, ++ref_seq_, vx_, vy_, config_.ttl_s});
  ++references_sent_;
  dirty_ = false;
  next_ref_ns_ = now_ns + static_cast<std::uint64_t>(config_.resend_period_s * 1e9);
}

}  // namespace edgeflight::console
