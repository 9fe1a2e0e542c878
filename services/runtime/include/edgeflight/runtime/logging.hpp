#pragma once
// Logging set-up (spdlog) and a rate limiter for warnings in hot paths.
#include <spdlog/spdlog.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace edgeflight::runtime {

// Parses trace|debug|info|warn|error|critical|off; throws std::invalid_argument naming the value.
spdlog::level::level_enum parse_log_level(std::string_view text);

// Configures the default logger for a process. The EF_LOG_LEVEL environment variable, when set,
// overrides `level` so that a deployed unit can be made verbose without editing its command line.
void setup_logging(const std::string& process_name, const std::string& level);

// At most one message per `period_ns`; the next one that gets through says how many were
// suppressed, so a flood of bad frames costs a counter increment, not a log line each.
class RateLimitedLog {
 public:
  explicit RateLimitedLog(std::uint64_t period_ns = 1'000'000'000ull) : period_ns_(period_ns) {}

  template <typename... Args>
  void warn(std::uint64_t now_ns, spdlog::format_string_t<Args...> fmt, Args&&... args) {
    if (!admit(now_ns)) return;
    const auto msg = fmt::format(fmt, std::forward<Args>(args)...);
    if (suppressed_reported_ > 0) {
      spdlog::warn("{} ({} similar suppressed)", msg, suppressed_reported_);
    } else {
      spdlog::warn("{}", msg);
    }
  }

  std::uint64_t suppressed() const { return suppressed_total_; }

 private:
  bool admit(std::uint64_t now_ns);

  std::uint64_t period_ns_;
  std::uint64_t last_ns_ = 0;
  bool any_ = false;
  std::uint64_t pending_ = 0;
  std::uint64_t suppressed_reported_ = 0;
  std::uint64_t suppressed_total_ = 0;
};

}  // namespace edgeflight::runtime
