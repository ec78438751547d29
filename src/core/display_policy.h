// When a window's main thread draws, as a player does: the newest analysed frame, and the
// avatar's in-between refreshes only where they do not make the next frame wait.
//
// The pipeline's main thread (app/pipeline.cpp) takes analysed frames from a channel and draws
// each in tens of ms on a software renderer, which can be slower than the frame period. With
// `skipStale` (a window fed in real time: a paced replay or a camera) it takes the newest frame
// waiting and skips the older ones (Channel::popNewestFor counts them), so latency stays near one
// frame period plus one draw instead of growing with the queue; without it (headless `--out`, a
// fast replay) every frame is drawn.
// Between frames the avatar panel is refreshed at display rate (refreshDue): at most every
// kMinRefreshUs, never busier than half the time (a refresh no sooner than its own cost after
// the last draw), and, when the frames come at a known period, not when a refresh started now
// would still be running when the next frame is due (it would add its cost to that frame's
// latency). A frame that is late does not hold refreshes back.
//
// All times are the caller's (microseconds on one monotonic clock): tests drive it with
// synthetic times. Not thread-safe: the main thread only.
#pragma once

#include <algorithm>
#include <cstdint>

namespace mimic::core {

class DisplayPolicy {
 public:
  static constexpr int64_t kMinRefreshUs = 16667;  // 60 Hz

  // framePeriodUs: the source's frame period when it is fed in real time, else 0 (unknown: no
  // hold-off for the next frame).
  DisplayPolicy(bool skipStale, int64_t framePeriodUs)
      : skipStale_(skipStale), periodUs_(framePeriodUs) {}

  bool skipStale() const { return skipStale_; }

  // A frame was taken from the channel; `glassUs` is when it was captured (a camera) or due (a
  // paced file): the next one is expected a period later.
  void frameTaken(int64_t glassUs) { lastFrameUs_ = glassUs; }
  // A frame's drawing or a refresh ran from `startUs` to `endUs`. Until a refresh has been
  // timed, a frame's draw (which includes the avatar's) stands for its cost.
  void frameDrawn(int64_t startUs, int64_t endUs) {
    lastDrawEndUs_ = endUs;
    if (!refreshTimed_) lastRefreshCostUs_ = endUs - startUs;
  }
  void refreshed(int64_t startUs, int64_t endUs) {
    lastDrawEndUs_ = endUs;
    lastRefreshCostUs_ = endUs - startUs;
    refreshTimed_ = true;
  }

  // No frame waiting at `nowUs`: whether to refresh the avatar panel now.
  bool refreshDue(int64_t nowUs) const {
    if (nowUs - lastDrawEndUs_ < std::max(kMinRefreshUs, lastRefreshCostUs_)) return false;
    if (periodUs_ > 0 && lastFrameUs_ >= 0) {
      const int64_t nextDueUs = lastFrameUs_ + periodUs_;
      if (nowUs < nextDueUs && nowUs + lastRefreshCostUs_ > nextDueUs) return false;
    }
    return true;
  }

 private:
  bool skipStale_;
  int64_t periodUs_;
  int64_t lastFrameUs_ = -1;
  int64_t lastDrawEndUs_ = 0;
  int64_t lastRefreshCostUs_ = 0;
  bool refreshTimed_ = false;
};

}  // namespace mimic::core
