#include "edgeflight/runtime/executor.hpp"

#include "edgeflight/runtime/clock.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

namespace edgeflight::runtime {

namespace {
sigset_t shutdown_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

void block_shutdown_signals() {
  const sigset_t set = shutdown_set();
  if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) {
    throw std::runtime_error("cannot block SIGINT/SIGTERM");
  }
}

Executor::Executor() {
  block_shutdown_signals();
  event_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  const sigset_t set = shutdown_set();
  signal_fd_ = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
  if (event_fd_ < 0 || signal_fd_ < 0) {
    throw std::runtime_error(std::string("executor: cannot create eventfd/signalfd: ") + std::strerror(errno));
  }
}

Executor::~Executor() {
  if (event_fd_ >= 0) close(event_fd_);
  if (signal_fd_ >= 0) close(signal_fd_);
}

Executor::TimerId Executor::add_timer(std::uint64_t period_ns, std::function<void()> callback) {
  if (period_ns == 0) throw std::invalid_argument("timer period must be > 0 ns");
  timers_.push_back({period_ns, monotonic_ns() + period_ns, std::move(callback)});
  timers_changed_ = true;
  return timers_.size() - 1;
}

std::uint64_t Executor::missed_ticks(TimerId id) const { return id < timers_.size() ? timers_[id].missed : 0; }

void Executor::set_timer_active(TimerId id, bool active) {
  if (id >= timers_.size() || timers_[id].active == active) return;
  timers_[id].active = active;
  if (active) timers_[id].next_ns = monotonic_ns() + timers_[id].period_ns;
  timers_changed_ = true;
}

void Executor::add_source(Source* source) {
  sources_.push_back(source);
}

void Executor::remove_source(Source* source) {
  sources_.erase(std::remove(sources_.begin(), sources_.end(), source), sources_.end());
}

void Executor::notify(Source* source) {
  source->ready_.store(true, std::memory_order_release);
  if (source->inline_.load(std::memory_order_relaxed) && run_inline()) return;
  if (source->wakes_.load(std::memory_order_relaxed)) wake();
}

bool Executor::run_inline() {
  // Never blocks a DDS thread: if the spinning thread is running callbacks, has not parked yet or
  // is waking up, it is woken (again) and serves the source itself.
  if (waking_.load(std::memory_order_acquire)) return false;
  std::unique_lock lock(work_mutex_, std::try_to_lock);
  // The mutex is recursive: a thread already inside callbacks (a write delivered within the same
  // process on the writer's thread) gets it again, and must not re-enter them.
  if (!lock.owns_lock() || !parked_ || inline_thread_ == std::this_thread::get_id()) return false;
  if (waking_.load(std::memory_order_acquire)) return false;
  inline_thread_ = std::this_thread::get_id();
  bool changed = false;
  try {
    timers_changed_ = false;
    run_ready_sources();
    changed = timers_changed_;
  } catch (...) {
    // A callback that throws on a DDS thread would end the process without a word: hand the
    // exception to the spinning thread, which rethrows it from spin() as if it had run there.
    inline_error_ = std::current_exception();
    changed = true;
  }
  inline_thread_ = std::thread::id();
  inline_runs_.fetch_add(1, std::memory_order_relaxed);
  // The parked thread computed its timeout from the timers as they were.
  if (changed || stop_.load()) wake();
  return true;
}

void Executor::wake() {
  const std::uint64_t one = 1;
  [[maybe_unused]] auto n = write(event_fd_, &one, sizeof one);
}

void Executor::request_stop() {
  stop_.store(true);
  wake();
}

void Executor::run_ready_sources() {
  // By index: a callback may add a subscription (and so grow the vector).
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    Source* s = sources_[i];
    if (s->ready_.exchange(false, std::memory_order_acq_rel)) s->drain();
  }
}

int Executor::spin() { return spin_until(std::numeric_limits<std::uint64_t>::max()); }

int Executor::spin_for(std::uint64_t duration_ns) { return spin_until(monotonic_ns() + duration_ns); }

int Executor::spin_until(std::uint64_t deadline_ns) {
  std::unique_lock lock(work_mutex_);
  while (!stop_.load()) {
    const std::uint64_t now = monotonic_ns();
    if (now >= deadline_ns) return 0;
    std::uint64_t wake = deadline_ns;
    // By index: a callback may add a timer (and so grow the vector) or pause one.
    for (std::size_t i = 0; i < timers_.size(); ++i) {
      if (!timers_[i].active) continue;
      if (timers_[i].next_ns <= now) {
        timers_[i].callback();
        Timer& t = timers_[i];
        const std::uint64_t late = now - t.next_ns;
        const std::uint64_t skipped = late / t.period_ns;
        t.missed += skipped;
        t.next_ns += (skipped + 1) * t.period_ns;
      }
      if (timers_[i].active) wake = std::min(wake, timers_[i].next_ns);
    }
    if (stop_.load()) break;
    const std::uint64_t now2 = monotonic_ns();
    const std::uint64_t wait_ns = wake > now2 ? wake - now2 : 0;
    timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000ull), static_cast<long>(wait_ns % 1'000'000'000ull)};
    pollfd fds[2] = {{event_fd_, POLLIN, 0}, {signal_fd_, POLLIN, 0}};
    parked_ = true;
    lock.unlock();
    const int rc = ppoll(fds, 2, &ts, nullptr);
    // Awake: no DDS thread may start an inline run now, or a stream of them could keep this
    // thread from its timers and signals (the mutex is not fair).
    waking_.store(true, std::memory_order_release);
    lock.lock();
    waking_.store(false, std::memory_order_release);
    parked_ = false;
    if (inline_error_) std::rethrow_exception(std::exchange(inline_error_, nullptr));
    if (rc < 0) {
      if (errno == EINTR) continue;
      return 0;
    }
    if (fds[1].revents & POLLIN) {
      signalfd_siginfo si{};
      if (read(signal_fd_, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
        stop_.store(true);
        return static_cast<int>(si.ssi_signo);
      }
    }
    if (fds[0].revents & POLLIN) {
      std::uint64_t count = 0;
      [[maybe_unused]] auto n = read(event_fd_, &count, sizeof count);
    }
    run_ready_sources();
  }
  return 0;
}

}  // namespace edgeflight::runtime
