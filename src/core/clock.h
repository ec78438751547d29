// Monotonic time in microseconds, the one clock every timestamp in mimic uses.
//
// It is CLOCK_MONOTONIC, the same clock V4L2 drivers stamp buffers with, so a frame's
// capture timestamp and a later "now" can be subtracted to get glass-to-glass latency.
#pragma once

#include <chrono>
#include <cstdint>
#include <ctime>

namespace mimic::core {

inline int64_t monotonicNowUs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

// Seconds elapsed on the steady clock since t0 (stage timers in logs and stats).
inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace mimic::core
