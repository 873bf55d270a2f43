#pragma once

// The two clocks of real time (docs/CONTRACTS.md): the monotonic one paces loops and measures
// timeouts, CLOCK_REALTIME stamps messages.

#include <chrono>
#include <cstdint>
#include <ctime>

namespace dbhg::sim {

/// Monotonic time [us] (arbitrary origin).
inline std::int64_t MonotonicUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// CLOCK_REALTIME [us since the epoch], the stamp of real-time messages.
inline std::int64_t RealtimeUs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

}  // namespace dbhg::sim
