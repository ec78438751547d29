// Records frames into a session folder (layout: capture/session_format.h), flushed as it goes:
// each frame's JPEG and then its timestamps line reach the kernel before write() returns, so
// a recorder killed at any moment (SIGKILL, power aside) leaves a session that replays up to
// its last written frame. session.json is written atomically at create() and at finish().
//
// create() errors:
//   "<dir>: cannot create folder (<reason>)"
//   "<dir>: already holds a session (session.json): record into a new folder"
//   file errors of core/atomic_file.h naming the file ("<dir>/frames.mjpeg: cannot write (...)")
// write() errors: "<dir>/frames.mjpeg: cannot encode frame <seq> as JPEG", file errors.
//
// Thread safety: one thread calls write() and finish() (the capture thread).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "capture/frame.h"
#include "capture/session_format.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace mimic::capture {

class SessionWriter {
 public:
  struct Options {
    // 95: a mean absolute difference under 3 grey levels from the source (tested), about 40 KB
    // a 640x360 frame.
    int jpegQuality = 95;
    int syncEvery = 0;  // fdatasync both logs every N frames (0: never; survives SIGKILL)
  };

  // Creates `dir` (and parents) and writes session.json with complete = false. `info`'s
  // jpegQuality, complete and frameCount are set by the writer.
  static core::Result<SessionWriter> create(const std::string& dir, SessionInfo info,
                                            Options options);
  static core::Result<SessionWriter> create(const std::string& dir, SessionInfo info) {
    return create(dir, std::move(info), Options{});
  }

  // Appends one frame: its JPEG to frames.mjpeg, then its line to timestamps.csv.
  core::Result<void> write(const Frame& frame);

  // Syncs and closes the logs and rewrites session.json with complete = true and the frame
  // count. A session never finished (the process killed) stays complete = false.
  core::Result<void> finish();

  int64_t frames() const { return frames_; }
  const std::string& dir() const { return dir_; }
  std::string tracePath() const { return dir_ + "/" + kSessionTrace; }

 private:
  SessionWriter(std::string dir, SessionInfo info, Options options, core::AppendFile frames,
                core::AppendFile timestamps)
      : dir_(std::move(dir)),
        info_(std::move(info)),
        options_(options),
        frames_log_(std::move(frames)),
        timestamps_log_(std::move(timestamps)) {}

  std::string dir_;
  SessionInfo info_;
  Options options_;
  core::AppendFile frames_log_;
  core::AppendFile timestamps_log_;
  int64_t frames_ = 0;
  bool finished_ = false;
  std::vector<uchar> jpeg_;  // reused per frame
  std::string line_;
};

}  // namespace mimic::capture
