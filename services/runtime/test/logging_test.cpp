#include "edgeflight/runtime/logging.hpp"

#include <gtest/gtest.h>

namespace edgeflight::runtime {
namespace {

TEST(Logging, ParseLevels) {
  EXPECT_EQ(parse_log_level("debug"), spdlog::level::debug);
  EXPECT_EQ(parse_log_level("error"), spdlog::level::err);
  EXPECT_THROW(parse_log_level("loud"), std::invalid_argument);
}

TEST(Logging, RateLimitSuppressesWithinPeriod) {
  RateLimitedLog log(1'000'000'000ull);
  for (int i = 0; i < 100; ++i) log.warn(1'000 + static_cast<std::uint64_t>(i) * 1'000'000ull, "bad frame {}", i);
  EXPECT_EQ(log.suppressed(), 99u);
  log.warn(3'000'000'000ull, "bad frame again");
  EXPECT_EQ(log.suppressed(), 99u);
}

}  // namespace
}  // namespace edgeflight::runtime
