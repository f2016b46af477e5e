// The one clock every latency figure is measured with, and the CPU clocks the cost figures are.
#pragma once

#include <time.h>

#include <chrono>
#include <cstdint>

namespace doppel {

using SteadyClock = std::chrono::steady_clock;

inline int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             SteadyClock::now().time_since_epoch())
      .count();
}

namespace detail {
inline int64_t clock_ns(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}
}  // namespace detail

// User + system CPU time of every thread of the process, and of the calling thread only.
inline int64_t process_cpu_ns() { return detail::clock_ns(CLOCK_PROCESS_CPUTIME_ID); }
inline int64_t thread_cpu_ns() { return detail::clock_ns(CLOCK_THREAD_CPUTIME_ID); }

}  // namespace doppel
