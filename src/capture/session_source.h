// Frames from a recorded session folder (capture/session_format.h), as a FrameSource: replay
// with the recorded capture timestamps and sequence numbers.
//
// open() reads session.json and timestamps.csv and checks them against frames.mjpeg; frames
// are decoded one by one in next(). A session whose recorder was killed (session.json says
// complete = false) is replayed up to its last complete frame: a torn timestamps line or an
// unlisted image at the end of frames.mjpeg is ignored, and recoveryNote() says how many frames
// were recovered and what was ignored. A complete session must be exact.
//
// Pacing::kRealtime delivers frame i at (capture_us_i - capture_us_0) after the first frame was
// delivered, on CLOCK_MONOTONIC, like VideoFileSource; Pacing::kFast never waits. Both through
// RealtimePacer (capture/realtime_pacer.h).
//
// Errors from open() (each names the file):
//   "<dir>: no such folder"
//   "<dir>: not a session (no session.json)"
//   session.json errors of parseSessionJson()
//   "<dir>/timestamps.csv: cannot read (No such file or directory)" (and frames.mjpeg alike)
//   "<dir>/timestamps.csv: line 1: expected the header \"seq,capture_us,...\""
//   "<dir>/timestamps.csv: line <L>: expected seq,capture_us,arrival_us,offset,bytes (integers)"
//   "<dir>/timestamps.csv: line <L>: frame at byte <o> does not follow the previous one
//       (ends at <e>)"
//   "<dir>/timestamps.csv: line <L>: seq <s> does not increase (previous <p>)"
//   "<dir>/frames.mjpeg: holds <n> bytes, but timestamps.csv lists <N> frames ending at byte <e>
//       (frames and timestamps disagree)"
//   "<dir>/timestamps.csv: lists <N> frames, session.json says <M>"   (complete sessions)
//   "<dir>/frames.mjpeg: <k> bytes after the last frame listed in timestamps.csv (<N> frames)"
//       (complete sessions)
//   "<dir>: session holds no frames"
// Errors from next():
//   "<dir>/frames.mjpeg: frame <i> (seq <s>, bytes <a>..<b>) is not a decodable JPEG"
//
// Thread safety: as FrameSource (next() from one thread, interrupt() from any).
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "capture/frame_source.h"
#include "capture/realtime_pacer.h"
#include "capture/session_format.h"

namespace mimic::capture {

struct SessionFrameEntry {
  int64_t seq = 0;
  int64_t captureUs = 0;
  int64_t arrivalUs = 0;
  int64_t offset = 0;
  int64_t bytes = 0;
};

class SessionSource final : public FrameSource {
 public:
  // True when `path` is a folder holding session.json.
  static bool isSession(const std::string& path);

  static core::Result<std::unique_ptr<SessionSource>> open(const std::string& dir, Pacing pacing);
  ~SessionSource() override;

  core::Result<std::optional<Frame>> next() override;
  void interrupt() override;
  std::string describe() const override;
  double nominalFps() const override { return info_.fps; }
  int64_t expectedFrameCount() const override { return static_cast<int64_t>(entries_.size()); }

  const SessionInfo& info() const { return info_; }
  const std::vector<SessionFrameEntry>& entries() const { return entries_; }
  // Empty for a complete session; for a killed one, e.g. "<dir>: the recording was not
  // finished (killed?): recovered 41 frames; ignored a torn timestamps.csv line and 5133 bytes
  // of frames.mjpeg after the last listed frame".
  const std::string& recoveryNote() const { return recoveryNote_; }

 private:
  SessionSource(std::string dir, Pacing pacing) : dir_(std::move(dir)), pacer_(pacing) {}

  std::string dir_;
  SessionInfo info_;
  std::vector<SessionFrameEntry> entries_;
  std::string recoveryNote_;
  std::FILE* frames_ = nullptr;
  std::vector<uchar> jpeg_;
  size_t next_ = 0;
  bool finished_ = false;
  RealtimePacer pacer_;  // also holds the interrupt
};

}  // namespace mimic::capture
