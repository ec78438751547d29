// Where frames come from: a V4L2 camera, a video file or an image sequence.
//
// Thread safety: next() is called from one thread (the capture thread); interrupt() may be
// called from any thread, at any time, to make a blocked or future next() return promptly.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "capture/frame.h"
#include "core/error.h"

namespace mimic::capture {

// How a file source delivers frames: at the recorded rate, like a camera (live-like), or
// as fast as the consumer takes them (offline, deterministic).
enum class Pacing { kRealtime, kFast };

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // The next frame; nullopt at the end of the stream (or after interrupt()); an error when
  // the source broke (e.g. "clip.mp4: truncated: stream ended at frame 40 of 72"). After an
  // error or the end, further calls return nullopt.
  virtual core::Result<std::optional<Frame>> next() = 0;

  // Wakes a blocked next() and makes every later call return nullopt. Idempotent.
  virtual void interrupt() = 0;

  // Human-readable name of the source ("/dev/video0 640x480 MJPEG 30 fps", a file path).
  virtual std::string describe() const = 0;

  // Nominal frame rate (0 when unknown).
  virtual double nominalFps() const = 0;

  // How many frames the source expects to deliver (from a file's header), or -1 (a camera, or
  // unknown). For progress reports only: the true count is what next() delivers.
  virtual int64_t expectedFrameCount() const { return -1; }
};

}  // namespace mimic::capture
