#include "edgeflight/runtime/scheduling.hpp"

#include <gtest/gtest.h>

#include <sched.h>

#include <stdexcept>
#include <thread>

namespace edgeflight::runtime {
namespace {

TEST(CpuList, ParsesSinglesRangesAndLists) {
  EXPECT_EQ(parse_cpu_list("1"), (std::vector<int>{1}));
  EXPECT_EQ(parse_cpu_list("0-3"), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(parse_cpu_list("3,0,2-3"), (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(format_cpu_list({0, 2, 3, 4, 7}), "0,2-4,7");
  EXPECT_EQ(format_cpu_list(parse_cpu_list("5,1-2")), "1-2,5");
}

TEST(CpuList, RejectsWhatIsNotAList) {
  for (const char* bad : {"", "a", "1-", "-1", "3-1", "1,,2", "1.5", "99999", " 1"}) {
    EXPECT_THROW(parse_cpu_list(bad), std::invalid_argument) << bad;
  }
}

// Pins this thread to one CPU it may use; a thread started afterwards inherits it.
TEST(CpuAffinity, PinningAppliesToThreadsCreatedAfterwards) {
  const std::vector<int> before = allowed_cpus();
  ASSERT_FALSE(before.empty());
  const std::vector<int> one{before.back()};
  std::thread probe_thread;
  std::vector<int> in_child;
  std::thread worker([&] {
    pin_to_cpus(one);
    EXPECT_EQ(allowed_cpus(), one);
    probe_thread = std::thread([&] { in_child = allowed_cpus(); });
    probe_thread.join();
  });
  worker.join();
  EXPECT_EQ(in_child, one);
  EXPECT_EQ(allowed_cpus(), before);  // the test's own thread was not touched
}

TEST(CpuAffinity, ACpuThatIsNotThereIsAnErrorNotASilentFallback) {
  const std::vector<int> before = allowed_cpus();
  ASSERT_FALSE(before.empty());
  std::thread worker([&] {
    std::vector<int> asked{before.front(), CPU_SETSIZE - 1};  // the second is never present here
    try {
      pin_to_cpus(asked);
      ADD_FAILURE() << "pinning to a missing CPU succeeded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(format_cpu_list(asked)), std::string::npos) << e.what();
    }
    try {
      pin_to_cpus({CPU_SETSIZE - 1});
      ADD_FAILURE() << "pinning to only a missing CPU succeeded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("may use"), std::string::npos) << e.what();
    }
  });
  worker.join();
}

TEST(RealtimePriority, OutOfRangeIsRefused) {
  EXPECT_THROW(set_realtime_priority(0), std::runtime_error);
  EXPECT_THROW(set_realtime_priority(kMaxRtPriority + 1), std::runtime_error);
}

// Privileged (CI runs as root): the priority holds in threads created afterwards. Unprivileged:
// the error says what is missing instead of running at normal priority silently.
TEST(RealtimePriority, InheritedByLaterThreadsOrRefusedWithTheReason) {
  int in_child = -1;
  bool refused = false;
  std::string why;
  std::thread worker([&] {
    try {
      set_realtime_priority(3);
    } catch (const std::runtime_error& e) {
      refused = true;
      why = e.what();
      return;
    }
    EXPECT_EQ(realtime_priority(), 3);
    std::thread child([&] { in_child = realtime_priority(); });
    child.join();
  });
  worker.join();
  if (refused) {
    EXPECT_NE(why.find("CAP_SYS_NICE"), std::string::npos) << why;
  } else {
    EXPECT_EQ(in_child, 3);
  }
  EXPECT_EQ(realtime_priority(), 0);  // the test's own thread was not touched
}

}  // namespace
}  // namespace edgeflight::runtime
