#include "edgeflight/runtime/executor.hpp"

#include <gtest/gtest.h>

#include "edgeflight/runtime/clock.hpp"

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

TEST(Executor, PausedTimerNeitherRunsNorWakes) {
  Executor ex;
  int paused_ticks = 0, ticks = 0;
  const auto paused = ex.add_timer(1'000'000, [&] { ++paused_ticks; });
  ex.set_timer_active(paused, false);
  ex.add_timer(5'000'000, [&] {
    ++ticks;
    if (ticks == 4) ex.set_timer_active(paused, true);  // resumed from a callback
    if (ticks == 8) ex.request_stop();
  });
  ex.spin();
  // Paused for the first 20 ms, then 1 ms ticks for about 20 ms.
  EXPECT_GT(paused_ticks, 5);
  EXPECT_LT(paused_ticks, 40);
}

TEST(Executor, PausedTimerAloneLetsSpinSleep) {
  Executor ex;
  int ticks = 0;
  const auto t = ex.add_timer(1'000'000, [&] { ++ticks; });
  ex.set_timer_active(t, false);
  ex.spin_for(20'000'000);
  EXPECT_EQ(ticks, 0);
}

TEST(Executor, SourceThatDoesNotWakeIsDrainedOnTheNextWakeUp) {
  Executor ex;
  struct Stamped : Executor::Source {
    std::uint64_t drained_ns = 0;
    void drain() override { drained_ns = monotonic_ns(); }
  } quiet;
  quiet.set_wakes(false);
  ex.add_source(&quiet);
  const std::uint64_t t0 = monotonic_ns();
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ex.notify(&quiet);
  });
  ex.spin_for(50'000'000);  // the only wake-up: the end of spin_for's wait
  t.join();
  ASSERT_NE(quiet.drained_ns, 0u);
  // Not before the wait ended (a notify that woke the executor would drain it at ~5 ms).
  EXPECT_GE(quiet.drained_ns - t0, 45'000'000u);
}

}  // namespace
}  // namespace edgeflight::runtime
