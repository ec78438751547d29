// A source played N times in a row (mimic replay --loop N), for soak runs.
//
// Each pass re-opens the recording through the factory (a fresh decoder each time, as a user
// restarting the replay would get). Sequence numbers and timestamps continue across the seam:
// pass k's frames are numbered after pass k-1's, and its timestamps are shifted so that the first
// frame of a pass comes one nominal period after the last frame of the previous pass. Downstream
// stages (the tracker, the motion models) therefore see one long, monotonic stream. A paced
// (realtime) source paces each pass from its own start: a pass's first frame comes as soon as
// it is decoded, so the wall-clock gap at a seam is the re-opening time, not one period.
//
// Thread safety: as FrameSource (next() from one thread, interrupt() from any).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>

#include "capture/frame_source.h"

namespace mimic::capture {

class LoopingSource final : public FrameSource {
 public:
  using Factory = std::function<core::Result<std::unique_ptr<FrameSource>>()>;

  // Requires passes >= 1. The first pass is opened here (its error is returned).
  static core::Result<std::unique_ptr<LoopingSource>> open(Factory factory, int passes);

  core::Result<std::optional<Frame>> next() override;
  void interrupt() override;
  std::string describe() const override;
  double nominalFps() const override { return fps_; }
  int64_t expectedFrameCount() const override;

 private:
  LoopingSource(Factory factory, int passes, std::unique_ptr<FrameSource> first);

  Factory factory_;
  int passes_;
  int pass_ = 0;
  std::string name_;
  double fps_ = 0;
  int64_t seqBase_ = 0, tsBaseUs_ = 0;  // added to the current pass's seq and timestamps
  int64_t lastSeq_ = -1, lastTsUs_ = 0;  // of the last frame delivered
  bool rebase_ = false;                  // the next frame is a new pass's first
  std::atomic<int64_t> firstPassFrames_{-1};
  mutable std::mutex mutex_;  // guards current_ against interrupt() while a pass is swapped
  std::unique_ptr<FrameSource> current_;
  std::atomic<bool> interrupted_{false};
};

}  // namespace mimic::capture
