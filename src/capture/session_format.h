// The on-disk layout of a recorded session (`mimic record`), shared by SessionWriter and
// SessionSource. A session is a folder:
//
//   session.json     what was recorded: {"format":"mimic-session","version":1,
//                    "mimic_version":"0.1.0","source":"/dev/video0 640x480 MJPEG 30 fps",
//                    "device":"/dev/video0","pixel_format":"MJPEG","width":640,"height":480,
//                    "fps":30,"jpeg_quality":95,"frames":"frames.mjpeg",
//                    "timestamps":"timestamps.csv","trace":"trace.jsonl",
//                    "complete":false|true,"frame_count":N (only when complete)}
//                    Written atomically when recording starts (complete false) and again when
//                    it ends cleanly (complete true, frame_count).
//   frames.mjpeg     the camera frames as JPEG images (quality 95) concatenated, appended one
//                    whole image per frame: FFmpeg reads it as `ffmpeg -f mjpeg -i frames.mjpeg`.
//   timestamps.csv   header "seq,capture_us,arrival_us,offset,bytes", then one line per frame,
//                    appended after its image: the source's sequence number, the capture
//                    timestamp (CLOCK_MONOTONIC µs, V4L2's driver stamp), when mimic received
//                    it, and where its JPEG lies in frames.mjpeg.
//   trace.jsonl      the per-frame analysis trace of the live run (app/trace_writer.h), one
//                    line appended per processed frame (live drops frames: its seq says which).
//
// Because a frame's image is appended before its timestamps line, a session whose recorder
// was killed holds, for every complete timestamps line, a complete image: the reader keeps
// those frames and ignores the torn tail (an unlisted or half-written image, half a line).
#pragma once

#include <cstdint>
#include <string>

#include "core/error.h"

namespace mimic::capture {

inline constexpr const char* kSessionJson = "session.json";
inline constexpr const char* kSessionFrames = "frames.mjpeg";
inline constexpr const char* kSessionTimestamps = "timestamps.csv";
inline constexpr const char* kSessionTrace = "trace.jsonl";
inline constexpr const char* kSessionTimestampsHeader = "seq,capture_us,arrival_us,offset,bytes";
inline constexpr int kSessionFormatVersion = 1;

struct SessionInfo {
  std::string mimicVersion;
  std::string source;       // FrameSource::describe() of what was recorded
  std::string device;       // the camera device, "" when not a camera
  std::string pixelFormat;  // the camera's format ("MJPEG", "YUYV"), "" when unknown
  int width = 0, height = 0;
  double fps = 0;  // nominal
  int jpegQuality = 95;
  bool complete = false;    // the recording ended cleanly
  int64_t frameCount = -1;  // when complete
};

// session.json text for `info`.
std::string sessionJson(const SessionInfo& info);
// Parses session.json text; errors name `path`, e.g.
//   "<path>: not valid JSON", "<path>: not a mimic session (format is not \"mimic-session\")",
//   "<path>: unsupported session version 7 (expected 1)", "<path>: width: missing or not a number".
core::Result<SessionInfo> parseSessionJson(const std::string& text, const std::string& path);

}  // namespace mimic::capture
