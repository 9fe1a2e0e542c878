#include "edgeflight/runtime/executor.hpp"

#include <gtest/gtest.h>

#include "edgeflight/runtime/clock.hpp"

#include <csignal>
#include <algorithm>
#include <atomic>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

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

// Records the thread each drain ran on and whether two drains ever overlapped.
struct ThreadRecordingSource : Executor::Source {
  std::atomic<int> running{0};
  std::atomic<bool> overlapped{false};
  std::vector<std::thread::id> threads;
  std::function<void()> work;
  void drain() override {
    if (running.fetch_add(1) != 0) overlapped = true;
    threads.push_back(std::this_thread::get_id());
    if (work) work();
    running.fetch_sub(1);
  }
};

// An executor with one source that runs inline.
struct InlineSource : ::testing::Test {
  Executor ex;
  ThreadRecordingSource src;
  void SetUp() override {
    src.set_runs_inline(true);
    ex.add_source(&src);
  }
};

TEST_F(InlineSource, RunsOnTheNotifyingThreadWhileTheExecutorIsParked) {
  std::thread::id notifier;
  std::thread t([&] {
    notifier = std::this_thread::get_id();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the executor is parked by then
    ex.notify(&src);
    ex.request_stop();
  });
  ex.spin_for(2'000'000'000);
  t.join();
  ASSERT_EQ(src.threads.size(), 1u);
  EXPECT_EQ(src.threads[0], notifier);
  EXPECT_EQ(ex.inline_runs(), 1u);
}

TEST_F(InlineSource, IsServedByTheSpinThreadWhenTheExecutorIsBusy) {
  std::atomic<bool> in_timer{false};
  int ticks = 0;
  ex.add_timer(1'000'000, [&] {
    if (++ticks > 1) return;
    in_timer = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(30));  // busy: not parked
    in_timer = false;
  });
  std::thread t([&] {
    while (!in_timer) std::this_thread::yield();
    ex.notify(&src);  // must not run now, beside the timer callback, nor block this thread
  });
  ex.spin_for(100'000'000);
  t.join();
  ASSERT_EQ(src.threads.size(), 1u);
  EXPECT_EQ(src.threads[0], std::this_thread::get_id());
  EXPECT_EQ(ex.inline_runs(), 0u);
}

TEST_F(InlineSource, IsNotRunWhileNobodySpins) {
  std::thread t([&] { ex.notify(&src); });  // the owner is still setting up, not spinning
  t.join();
  EXPECT_TRUE(src.threads.empty());
  ex.spin_for(5'000'000);
  ASSERT_EQ(src.threads.size(), 1u);
  EXPECT_EQ(src.threads[0], std::this_thread::get_id());
}

TEST_F(InlineSource, NeverOverlapsTimersOrItself) {
  src.work = [] { std::this_thread::sleep_for(std::chrono::microseconds(50)); };
  std::atomic<int> timer_running{0};
  std::atomic<bool> overlap_with_timer{false};
  ex.add_timer(200'000, [&] {
    timer_running = 1;
    if (src.running.load() != 0) overlap_with_timer = true;
    std::this_thread::sleep_for(std::chrono::microseconds(50));
    timer_running = 0;
  });
  std::atomic<bool> done{false};
  std::vector<std::thread> notifiers;
  for (int k = 0; k < 2; ++k) {
    notifiers.emplace_back([&] {
      while (!done) {
        ex.notify(&src);
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
    });
  }
  ex.spin_for(200'000'000);
  done = true;
  for (auto& n : notifiers) n.join();
  EXPECT_FALSE(src.overlapped.load());
  EXPECT_FALSE(overlap_with_timer.load());
  EXPECT_GT(src.threads.size(), 10u);
}

TEST_F(InlineSource, ResumingATimerWakesTheParkedExecutor) {
  std::uint64_t fired_ns = 0;
  const auto timer = ex.add_timer(2'000'000, [&] {
    fired_ns = monotonic_ns();
    ex.request_stop();
  });
  ex.set_timer_active(timer, false);
  src.work = [&] { ex.set_timer_active(timer, true); };
  std::uint64_t notified_ns = 0;
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    notified_ns = monotonic_ns();
    ex.notify(&src);
  });
  ex.spin_for(1'000'000'000);  // parked with no deadline but this one
  t.join();
  ASSERT_NE(fired_ns, 0u) << "the resumed timer never fired";
  EXPECT_EQ(ex.inline_runs(), 1u);
  // Fires one period after it was resumed, not when the parked wait would have ended (1 s).
  EXPECT_LT(fired_ns - notified_ns, 500'000'000u);
}

// A write inside a callback can be delivered to a reader of the same process on the writer's
// thread: the notification it causes must not run callbacks inside the running one.
TEST_F(InlineSource, ANotifyFromInsideAnInlineCallbackDoesNotReEnterIt) {
  int depth = 0, max_depth = 0, runs = 0;
  src.work = [&] {
    max_depth = std::max(max_depth, ++depth);
    if (++runs == 1) ex.notify(&src);  // "delivered" while this callback runs
    --depth;
  };
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ex.notify(&src);
  });
  ex.spin_for(200'000'000);
  t.join();
  EXPECT_EQ(max_depth, 1);
  EXPECT_FALSE(src.overlapped.load());
  EXPECT_EQ(runs, 2);  // the inner notification is served afterwards, not lost
}

TEST_F(InlineSource, AnExceptionThrownInlineLeavesSpinOnTheSpinningThread) {
  src.work = [] { throw std::runtime_error("callback failed"); };
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ex.notify(&src);
  });
  EXPECT_THROW(ex.spin_for(2'000'000'000), std::runtime_error);
  t.join();
  EXPECT_EQ(ex.inline_runs(), 1u);
}

}  // namespace
}  // namespace edgeflight::runtime
