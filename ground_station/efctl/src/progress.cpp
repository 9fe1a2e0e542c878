#include "progress.hpp"

#include <spdlog/sinks/sink.h>
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace edgeflight::efctl::recording {

void add_progress_flags(CLI::App* c, ProgressMode& mode) {
  auto* on = c->add_flag_callback("--progress", [&mode] { mode = ProgressMode::kOn; },
                                  "live status line on stderr even when it is not a terminal");
  auto* off = c->add_flag_callback("--no-progress", [&mode] { mode = ProgressMode::kOff; },
                                   "no status line, not even on a terminal");
  on->excludes(off);
}

// Forwards to the logger's own sinks, erasing the status line before and redrawing it after.
class StatusLine::LogSink : public spdlog::sinks::sink {
 public:
  LogSink(StatusLine& line, std::vector<spdlog::sink_ptr> inner) : line_(line), inner_(std::move(inner)) {}
  const std::vector<spdlog::sink_ptr>& inner() const { return inner_; }
  void log(const spdlog::details::log_msg& msg) override {
    std::lock_guard l(line_.mutex_);
    line_.erase_locked();
    for (auto& s : inner_) {
      if (s->should_log(msg.level)) {
        s->log(msg);
        s->flush();
      }
    }
    line_.draw_locked();
  }
  void flush() override {
    for (auto& s : inner_) s->flush();
  }
  void set_pattern(const std::string& pattern) override {
    for (auto& s : inner_) s->set_pattern(pattern);
  }
  void set_formatter(std::unique_ptr<spdlog::formatter> f) override {
    for (auto& s : inner_) s->set_formatter(f->clone());
  }

 private:
  StatusLine& line_;
  std::vector<spdlog::sink_ptr> inner_;
};

StatusLine::StatusLine(ProgressMode mode) {
  terminal_ = ::isatty(STDERR_FILENO) == 1;
  enabled_ = mode == ProgressMode::kOn || (mode == ProgressMode::kAuto && terminal_);
  if (!enabled_ || !terminal_) return;
  if (auto logger = spdlog::default_logger(); logger != nullptr) {
    sink_ = std::make_shared<LogSink>(*this, logger->sinks());
    logger->sinks().assign({sink_});
  }
}

StatusLine::~StatusLine() { finish(); }

void StatusLine::show(const std::string& text) {
  if (!enabled_) return;
  std::lock_guard l(mutex_);
  if (finished_) return;
  text_ = text;
  if (terminal_) {
    winsize ws{};
    if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 1 && text_.size() >= ws.ws_col)
      text_.resize(ws.ws_col - 1);
    draw_locked();
  } else {
    std::fprintf(stderr, "%s\n", text_.c_str());
    std::fflush(stderr);
  }
}

void StatusLine::finish() {
  if (!enabled_) return;
  std::lock_guard l(mutex_);
  if (finished_) return;
  erase_locked();
  finished_ = true;
  if (sink_ != nullptr) {
    if (auto logger = spdlog::default_logger(); logger != nullptr) logger->sinks() = sink_->inner();
    sink_.reset();
  }
}

void StatusLine::erase_locked() {
  if (!terminal_ || text_.empty() || finished_) return;
  std::fputs("\r\x1b[K", stderr);
  std::fflush(stderr);
}

void StatusLine::draw_locked() {
  if (!terminal_ || text_.empty() || finished_) return;
  std::fprintf(stderr, "\r%s\x1b[K", text_.c_str());
  std::fflush(stderr);
}

double RateMeter::update(std::uint64_t count, std::uint64_t now_ns) {
  if (any_ && now_ns > at_ns_) rate_ = static_cast<double>(count - count_) * 1e9 / static_cast<double>(now_ns - at_ns_);
  any_ = true;
  count_ = count;
  at_ns_ = now_ns;
  return rate_;
}

std::string format_clock(double seconds, bool tenths) {
  const double s = std::max(0.0, seconds);
  const auto whole = static_cast<long long>(tenths ? std::floor(s * 10.0) / 10.0 : std::floor(s));
  char b[48];
  const long long h = whole / 3600, m = whole / 60 % 60;
  const double sec = tenths ? std::fmod(std::floor(s * 10.0) / 10.0, 60.0) : static_cast<double>(whole % 60);
  if (h > 0) std::snprintf(b, sizeof b, tenths ? "%lld:%02lld:%04.1f" : "%lld:%02lld:%02.0f", h, m, sec);
  else std::snprintf(b, sizeof b, tenths ? "%lld:%04.1f" : "%lld:%02.0f", m, sec);
  return b;
}

std::string format_record_progress(const RecordProgress& p) {
  char b[256];
  std::snprintf(b, sizeof b, "record %s  topics %zu  msgs %llu  %.1f MiB  %.0f msg/s  drops %llu (dds %llu, queue %llu)",
                format_clock(p.elapsed_s).c_str(), p.topics, static_cast<unsigned long long>(p.messages),
                static_cast<double>(p.bytes) / 1048576.0, p.rate_hz,
                static_cast<unsigned long long>(p.lost_dds + p.dropped_queue), static_cast<unsigned long long>(p.lost_dds),
                static_cast<unsigned long long>(p.dropped_queue));
  std::string s = b;
  if (p.files > 1) s += "  file " + std::to_string(p.files);
  return s;
}

std::string format_play_progress(const PlayProgress& p) {
  char b[256];
  const double pct = p.duration_s > 0 ? 100.0 * std::min(p.position_s / p.duration_s, 1.0) : 100.0;
  std::snprintf(b, sizeof b, "play %s / %s (%.0f%%)  rate x%g  sent %llu/%llu", format_clock(p.position_s, true).c_str(),
                format_clock(p.duration_s, true).c_str(), pct, p.rate, static_cast<unsigned long long>(p.sent),
                static_cast<unsigned long long>(p.total));
  std::string s = b;
  if (p.failed > 0) s += "  failed " + std::to_string(p.failed);
  if (p.looping) s += "  loop " + std::to_string(p.loop + 1);
  return s;
}

}  // namespace edgeflight::efctl::recording
