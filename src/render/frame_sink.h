// Where composed images go: a video file (headless) or a window.
//
// Thread safety: a sink is used from one thread (the main thread; GLFW requires it for
// windows). Guarantees: a video file appears under its final name only after finish()
// succeeded; until then it is written to a hidden ".<name>.partial<ext>" beside it and a
// sink destroyed without finish() removes it.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace mimic::render {

// User input from a window, in the coordinates of the images shown (not of the window).
struct InputEvent {
  enum class Kind { kChar, kMousePress, kMouseRelease, kMouseMove };
  Kind kind = Kind::kChar;
  char32_t character = 0;  // kChar: the character typed ('?', 'a', ' ')
  cv::Point2f pos;         // mouse events: image pixels (may lie outside the image)
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Shows or encodes one BGR image. All images of a sink have the same size.
  virtual core::Result<void> show(const cv::Mat& bgr) = 0;
  // Processes window events; true once the user asked to close (always false for files).
  virtual bool closeRequested() { return false; }
  // Moves the input received since the last call to the end of `out` (nothing for files).
  virtual void takeEvents(std::vector<InputEvent>& out) { (void)out; }
  // Completes the output (renames the video into place).
  virtual core::Result<void> finish() = 0;
};

// The codec "auto" asks for: H.264 (plays in browsers, a fraction of MPEG-4 Part 2's size).
inline constexpr std::string_view kAutoCodecFirst = "avc1";
// What "auto" writes when OpenCV's FFmpeg backend has no encoder for the first choice.
inline constexpr std::string_view kAutoCodecFallback = "mp4v";

// Encodes images to `path` (container from the extension). `codec` is a FourCC ("avc1",
// "mp4v", "FFV1", ...) or "auto": `autoFirst` where the encoder opens, else `autoFallback`
// with one warning naming both. An explicit codec that cannot open is an error naming it.
// Images of odd width or height are padded to even ones by repeating the last column/row
// (H.264 and MPEG-4 encode 4:2:0 chroma; OpenCV would crop them); every image shown is one
// frame of the file.
core::Result<std::unique_ptr<FrameSink>> openVideoFileSink(
    const std::string& path, const std::string& codec, double fps, cv::Size size,
    std::string_view autoFirst = kAutoCodecFirst,
    std::string_view autoFallback = kAutoCodecFallback);

// Opens a GLFW window (OpenGL 3.3 core) that displays the images scaled to fit (letterboxed).
// Escape closes it; typed characters and left-button mouse events become InputEvents.
// Fails with a clear message when there is no display.
core::Result<std::unique_ptr<FrameSink>> openWindowSink(const std::string& title, cv::Size size);

}  // namespace mimic::render
