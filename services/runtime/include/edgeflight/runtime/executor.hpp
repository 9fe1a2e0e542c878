#pragma once
// A small executor. Timers and subscription callbacks run one at a time, never concurrently,
// so node code needs no locks: on the thread that calls spin(), or, for a source marked
// set_runs_inline, on the DDS thread that delivered the data while the spinning thread is parked
// in its wait (it cannot wake before that callback returns). Other DDS listener calls only raise
// a flag and write to an eventfd; SIGINT/SIGTERM arrive through a signalfd, so nothing runs
// inside a signal handler.
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace edgeflight::runtime {

// Blocks SIGINT and SIGTERM in the calling thread; threads created afterwards (Fast DDS's)
// inherit the mask, so the signals are delivered only through the executor's signalfd.
// Call before creating any DDS entity; Node's constructor does it.
void block_shutdown_signals();

class Executor {
 public:
  class Source {  // something that has work when woken (a subscription)
   public:
    virtual ~Source() = default;
    virtual void drain() = 0;
    // A source that does not wake the executor is still drained on every wake-up that something
    // else causes (or explicitly by its owner): for a stream the owner needs only now and then,
    // such as 500 Hz IMU samples read when a frame arrives, whose every sample would otherwise
    // cost a thread switch.
    void set_wakes(bool wakes) { wakes_.store(wakes, std::memory_order_relaxed); }
    bool wakes() const { return wakes_.load(std::memory_order_relaxed); }
    // A source on the latency path (a frame, a flow result) is served by the thread that
    // notifies it when the executor is parked, as the spinning thread would have been after
    // waking: one thread switch less per message, tens of microseconds on a VM. When the
    // executor is busy it is woken as usual. Every ready source is served then, as on a wake-up.
    void set_runs_inline(bool runs_inline) { inline_.store(runs_inline, std::memory_order_relaxed); }
    bool runs_inline() const { return inline_.load(std::memory_order_relaxed); }

   private:
    friend class Executor;
    std::atomic<bool> ready_{false};  // with wakes_, the only state a DDS thread touches
    std::atomic<bool> wakes_{true};
    std::atomic<bool> inline_{false};
  };

  Executor();
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  using TimerId = std::size_t;
  // First call after `period_ns`; a timer that falls behind skips missed ticks instead of
  // bursting, and counts them.
  TimerId add_timer(std::uint64_t period_ns, std::function<void()> callback);
  std::uint64_t missed_ticks(TimerId id) const;
  // A paused timer neither runs nor wakes the executor; resuming it schedules the next call one
  // period from now. Executor thread only.
  void set_timer_active(TimerId id, bool active);

  void add_source(Source* source);
  void remove_source(Source* source);
  // Thread-safe: marks `source` as ready and wakes spin() (or serves it inline, above).
  void notify(Source* source);
  // How many notifications were served inline (tests, statistics).
  std::uint64_t inline_runs() const { return inline_runs_.load(std::memory_order_relaxed); }

  // Runs until a shutdown signal or request_stop(). Returns the signal number that stopped it
  // (0 for request_stop()).
  int spin();
  // Runs for at most `duration_ns`, then returns (tests and tools that sample for a while).
  int spin_for(std::uint64_t duration_ns);
  // Thread-safe.
  void request_stop();
  bool stopping() const { return stop_.load(); }

 private:
  int spin_until(std::uint64_t deadline_ns);
  void run_ready_sources();
  bool run_inline();
  void wake();

  struct Timer {
    std::uint64_t period_ns;
    std::uint64_t next_ns;
    std::function<void()> callback;
    std::uint64_t missed = 0;
    bool active = true;
  };

  int event_fd_ = -1;
  int signal_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::vector<Timer> timers_;
  std::vector<Source*> sources_;
  // Held by whoever runs callbacks: the spinning thread, except while it waits in ppoll with
  // parked_ set. Recursive: a callback on the spinning thread may spin_for() (nested spins keep
  // it held, so nothing runs inline then). An inline callback must not spin.
  std::recursive_mutex work_mutex_;
  bool parked_ = false;                 // under work_mutex_
  bool timers_changed_ = false;         // under work_mutex_: an inline callback moved a timer
  std::thread::id inline_thread_;       // under work_mutex_: the DDS thread running callbacks now
  std::exception_ptr inline_error_;     // under work_mutex_: thrown inline, rethrown by spin()
  std::atomic<bool> waking_{false};     // the spinning thread left ppoll and wants the mutex
  std::atomic<std::uint64_t> inline_runs_{0};
};

}  // namespace edgeflight::runtime
