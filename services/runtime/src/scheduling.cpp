#include "edgeflight/runtime/scheduling.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

namespace edgeflight::runtime {

namespace {
constexpr int kMaxCpu = CPU_SETSIZE - 1;

int parse_cpu(std::string_view part, std::string_view whole) {
  int v = -1;
  const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
  if (part.empty() || ec != std::errc() || end != part.data() + part.size() || v < 0 || v > kMaxCpu) {
    throw std::invalid_argument("CPU list '" + std::string(whole) + "': '" + std::string(part) +
                                "' is not a CPU number 0.." + std::to_string(kMaxCpu));
  }
  return v;
}
}  // namespace

std::vector<int> parse_cpu_list(std::string_view text) {
  std::vector<int> cpus;
  if (text.empty()) throw std::invalid_argument("CPU list is empty (e.g. 1, 0-3, 0,2-3)");
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string_view item = text.substr(start, comma - start);
    const std::size_t dash = item.find('-');
    const int lo = parse_cpu(item.substr(0, dash), text);
    const int hi = dash == std::string_view::npos ? lo : parse_cpu(item.substr(dash + 1), text);
    if (hi < lo) throw std::invalid_argument("CPU list '" + std::string(text) + "': range '" + std::string(item) + "' is reversed");
    for (int c = lo; c <= hi; ++c) cpus.push_back(c);
    start = comma + 1;
  }
  std::sort(cpus.begin(), cpus.end());
  cpus.erase(std::unique(cpus.begin(), cpus.end()), cpus.end());
  return cpus;
}

std::string format_cpu_list(const std::vector<int>& cpus) {
  std::string out;
  for (std::size_t i = 0; i < cpus.size();) {
    std::size_t j = i;
    while (j + 1 < cpus.size() && cpus[j + 1] == cpus[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(cpus[i]);
    if (j > i) out += '-' + std::to_string(cpus[j]);
    i = j + 1;
  }
  return out;
}

void pin_to_cpus(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) {
    throw std::runtime_error("cannot run on CPUs " + format_cpu_list(cpus) + ": " + std::strerror(errno) +
                             " (this process may use " + format_cpu_list(allowed_cpus()) + ")");
  }
  // The kernel drops CPUs that do not exist or are outside the cpuset as long as one remains:
  // say so instead of running somewhere else than asked.
  if (const std::vector<int> got = allowed_cpus(); got != cpus) {
    throw std::runtime_error("cannot run on CPUs " + format_cpu_list(cpus) + ": only " + format_cpu_list(got) +
                             " of them exist for this process");
  }
}

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

void set_realtime_priority(int priority) {
  if (priority < kMinRtPriority || priority > kMaxRtPriority) {
    throw std::runtime_error("real-time priority " + std::to_string(priority) + " outside [" +
                             std::to_string(kMinRtPriority) + ", " + std::to_string(kMaxRtPriority) + "]");
  }
  sched_param p{};
  p.sched_priority = priority;
  // pthread_setschedparam, not sched_setscheduler: the latter is per process on paper but per
  // thread on Linux, and this says which one is meant.
  if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p); rc != 0) {
    throw std::runtime_error("cannot run at real-time priority " + std::to_string(priority) + " (SCHED_FIFO): " +
                             std::strerror(rc) +
                             (rc == EPERM ? " (needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO of at least this; "
                                            "leave the option out to run without)"
                                          : ""));
  }
}

int realtime_priority() {
  int policy = 0;
  sched_param p{};
  if (pthread_getschedparam(pthread_self(), &policy, &p) != 0) return 0;
  return policy == SCHED_FIFO || policy == SCHED_RR ? p.sched_priority : 0;
}

}  // namespace edgeflight::runtime
