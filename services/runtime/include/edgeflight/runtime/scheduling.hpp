#pragma once
// Where and how urgently a whole process runs: CPU affinity and a real-time priority, set on the
// main thread before the first DDS entity so that every Fast DDS thread inherits them.
//
// Why they exist: a frame crosses hw_bridge -> edgeflow_service -> controller_service, two DDS
// hops, while the computing takes ~30 us. On a VM each cross-core wake-up of a sleeping thread
// costs tens of microseconds (an inter-processor interrupt through the hypervisor), so the air
// side shares one core; and on a shared core a receiver runs only when the sender has finished
// sending to every other reader, unless it has a higher real-time priority: downstream stages
// above upstream ones (controller above EdgeFlow) take the data the moment it lands.
#include <string>
#include <string_view>
#include <vector>

namespace edgeflight::runtime {

// "1", "0-3", "0,2-3": the CPUs named, sorted and unique. Throws std::invalid_argument on
// anything else (empty, reversed range, negative, over 1023).
std::vector<int> parse_cpu_list(std::string_view text);
std::string format_cpu_list(const std::vector<int>& cpus);

// Restricts the calling thread, and so every thread it creates afterwards (Fast DDS's), to
// `cpus`. Call before the first DDS entity. Throws std::runtime_error naming the CPUs when the
// kernel refuses (a CPU this process may not use or that does not exist).
void pin_to_cpus(const std::vector<int>& cpus);
// The CPUs the calling thread may run on.
std::vector<int> allowed_cpus();

constexpr int kMinRtPriority = 1;
constexpr int kMaxRtPriority = 98;  // 99 is left to the kernel's own watchdog threads
// SCHED_FIFO at `priority` for the calling thread and the threads it creates afterwards. Throws
// std::runtime_error saying what is missing (root or CAP_SYS_NICE, an RLIMIT_RTPRIO) when refused.
void set_realtime_priority(int priority);
// SCHED_FIFO priority of the calling thread, 0 when it is not real-time.
int realtime_priority();

}  // namespace edgeflight::runtime
