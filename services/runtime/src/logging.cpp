#include "edgeflight/runtime/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <cstdlib>
#include <stdexcept>

namespace edgeflight::runtime {

spdlog::level::level_enum parse_log_level(std::string_view text) {
  static constexpr std::pair<std::string_view, spdlog::level::level_enum> kLevels[] = {
      {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug},
      {"info", spdlog::level::info},   {"warn", spdlog::level::warn},
      {"error", spdlog::level::err},   {"critical", spdlog::level::critical},
      {"off", spdlog::level::off}};
  for (const auto& [name, level] : kLevels) {
    if (name == text) return level;
  }
  throw std::invalid_argument("log level '" + std::string(text) +
                              "' is not one of trace|debug|info|warn|error|critical|off");
}

void setup_logging(const std::string& process_name, const std::string& level) {
  std::string effective = level;
  if (const char* env = std::getenv("EF_LOG_LEVEL"); env != nullptr && *env != '\0') {
    effective = env;
  }
  const auto lvl = parse_log_level(effective);
  // Logs go to stderr so that stdout stays clean for data (efctl echo --json, CSV).
  auto logger = spdlog::stderr_color_mt(process_name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  logger->set_level(lvl);
  spdlog::set_default_logger(logger);
}

bool RateLimitedLog::admit(std::uint64_t now_ns) {
  if (!any_ || now_ns - last_ns_ >= period_ns_) {
    any_ = true;
    last_ns_ = now_ns;
    suppressed_reported_ = pending_;
    pending_ = 0;
    return true;
  }
  ++pending_;
  ++suppressed_total_;
  return false;
}

}  // namespace edgeflight::runtime
