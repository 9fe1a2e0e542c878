#include "edgeflight/runtime/executor.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <thread>

namespace edgeflight::runtime {
namespace {

struct CountingSource : Executor::Source {
  int drains = 0;
  void drain() override { ++drains; }
};

TEST(Executor, TimerFiresAndStops) {
  Executor ex;
  int ticks = 0;
  ex.add_timer(2'000'000, [&] {
    if (++ticks == 5) ex.request_stop();
  });
  EXPECT_EQ(ex.spin(), 0);
  EXPECT_EQ(ticks, 5);
}

TEST(Executor, NotifyFromAnotherThreadDrainsOnSpinThread) {
  Executor ex;
  CountingSource src;
  ex.add_source(&src);
  const auto spin_thread = std::this_thread::get_id();
  std::thread::id drained_on;
  struct Probe : Executor::Source {
    Executor* ex;
    std::thread::id* where;
    void drain() override {
      *where = std::this_thread::get_id();
      ex->request_stop();
    }
  } probe;
  probe.ex = &ex;
  probe.where = &drained_on;
  ex.add_source(&probe);
  std::thread t([&] { ex.notify(&probe); });
  ex.spin();
  t.join();
  EXPECT_EQ(drained_on, spin_thread);
  EXPECT_EQ(src.drains, 0);  // only notified sources are drained
}

TEST(Executor, SigtermStopsSpinWithSignalNumber) {
  Executor ex;
  std::thread t([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    kill(getpid(), SIGTERM);
  });
  EXPECT_EQ(ex.spin(), SIGTERM);
  t.join();
}

TEST(Executor, SpinForReturns) {
  Executor ex;
  EXPECT_EQ(ex.spin_for(5'000'000), 0);
}

}  // namespace
}  // namespace edgeflight::runtime
