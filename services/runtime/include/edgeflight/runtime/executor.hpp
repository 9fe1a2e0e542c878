#pragma once
// A small single-threaded executor. Timers and subscription callbacks all run on the thread
// that calls spin(), so node code needs no locks. DDS listener threads only raise a flag and
// write to an eventfd; SIGINT/SIGTERM arrive through a signalfd, so nothing runs inside a
// signal handler.
#include <atomic>
#include <cstdint>
#include <functional>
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

   private:
    friend class Executor;
    std::atomic<bool> ready_{false};  // with wakes_, the only state a DDS thread touches
    std::atomic<bool> wakes_{true};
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
  // Thread-safe: marks `source` as ready and wakes spin().
  void notify(Source* source);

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
};

}  // namespace edgeflight::runtime
