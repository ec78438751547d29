#include "capture/realtime_pacer.h"

#include <chrono>

#include "core/clock.h"

namespace mimic::capture {

RealtimePacer::RealtimePacer(Pacing pacing)
    : pacing_(pacing),
      clock_{core::monotonicNowUs, [this](int64_t deadlineUs) { sleepOnMonotonic(deadlineUs); }} {}

RealtimePacer::RealtimePacer(Pacing pacing, Clock clock)
    : pacing_(pacing), clock_(std::move(clock)) {}

std::optional<int64_t> RealtimePacer::pace(int64_t mediaUs) {
  if (interrupted()) return std::nullopt;
  if (pacing_ == Pacing::kRealtime) {
    if (!started_) {
      started_ = true;
      originUs_ = clock_.nowUs();
      mediaOriginUs_ = mediaUs;
    } else {
      const int64_t dueUs = originUs_ + (mediaUs - mediaOriginUs_);
      if (clock_.nowUs() < dueUs) clock_.sleepUntil(dueUs);
    }
  }
  if (interrupted()) return std::nullopt;
  return clock_.nowUs();
}

void RealtimePacer::sleepOnMonotonic(int64_t deadlineUs) {
  // libstdc++'s steady_clock is CLOCK_MONOTONIC, the clock of core::monotonicNowUs().
  const std::chrono::steady_clock::time_point deadline{std::chrono::microseconds(deadlineUs)};
  std::unique_lock lock(mutex_);
  wake_.wait_until(lock, deadline, [&] { return interrupted_.load(); });
}

void RealtimePacer::interrupt() {
  {
    std::lock_guard lock(mutex_);
    interrupted_.store(true);
  }
  wake_.notify_all();
}

}  // namespace mimic::capture
