// Delivers recorded frames at the rate they were recorded, like a camera: the pacing that the
// file sources (VideoFileSource, SessionSource) share for Pacing::kRealtime.
//
// Contract of pace(mediaUs), called once per frame with its recorded timestamp:
//   - the first frame sets the origin and is due at once;
//   - frame i is due (mediaUs_i - mediaUs_0) after the origin, on the pacer's clock
//     (CLOCK_MONOTONIC, core::monotonicNowUs(), unless a test injects another); pace() sleeps
//     until then (never busy: a condition variable that interrupt() wakes) and returns the
//     arrival time, the clock read after the sleep;
//   - a frame that is already due is returned at once: a consumer that fell behind gets the
//     late frames without a wait until it has caught up (nothing is dropped), and a timestamp
//     that goes backwards (a recorded clock that jumped back) is simply due now. The origin is
//     never moved, so an oversleep or a late frame does not shift the frames after it. A
//     looping replay (LoopingSource) re-opens its source, and so gets a new pacer, each pass;
//   - with Pacing::kFast pace() never sleeps and returns the clock's current time;
//   - after interrupt() pace() returns nullopt, also when it was sleeping.
//
// Thread safety: pace() from one thread (the capture thread); interrupt() and interrupted()
// from any thread, at any time.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>

#include "capture/frame_source.h"

namespace mimic::capture {

class RealtimePacer {
 public:
  // The time the pacer reads and sleeps on, for tests to substitute (a counter they advance).
  struct Clock {
    std::function<int64_t()> nowUs;
    // Returns once nowUs() >= deadlineUs, or earlier once interrupt() was called.
    std::function<void(int64_t deadlineUs)> sleepUntil;
  };

  // Paces on CLOCK_MONOTONIC.
  explicit RealtimePacer(Pacing pacing);
  RealtimePacer(Pacing pacing, Clock clock);
  RealtimePacer(const RealtimePacer&) = delete;  // the default clock's sleep refers to `this`
  RealtimePacer& operator=(const RealtimePacer&) = delete;

  // Waits until the frame recorded at `mediaUs` is due; its arrival time, or nullopt once
  // interrupted.
  std::optional<int64_t> pace(int64_t mediaUs);

  // Ends a sleep in pace() and makes every later pace() return nullopt. Idempotent.
  void interrupt();
  bool interrupted() const { return interrupted_.load(); }

 private:
  void sleepOnMonotonic(int64_t deadlineUs);

  Pacing pacing_;
  Clock clock_;
  bool started_ = false;
  int64_t originUs_ = 0;       // clock time at which the first frame was delivered
  int64_t mediaOriginUs_ = 0;  // the first frame's recorded timestamp

  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> interrupted_{false};
};

}  // namespace mimic::capture
