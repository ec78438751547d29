// Where composed images go: a video file (headless) or a window.
//
// Thread safety: a sink is used from one thread (the main thread; GLFW requires it for
// windows). Guarantees: a video file appears under its final name only after finish()
// succeeded; until then it is written to a hidden ".<name>.partial<ext>" beside it and a
// sink destroyed without finish() removes it.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>

#include "core/error.h"

namespace mimic::render {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Shows or encodes one BGR image. All images of a sink have the same size.
  virtual core::Result<void> show(const cv::Mat& bgr) = 0;
  // Processes window events; true once the user asked to close (always false for files).
  virtual bool closeRequested() { return false; }
  // Completes the output (renames the video into place).
  virtual core::Result<void> finish() = 0;
};

// Encodes images to `path` (container from the extension, codec from `fourcc`, e.g. "mp4v").
core::Result<std::unique_ptr<FrameSink>> openVideoFileSink(const std::string& path,
                                                           const std::string& fourcc, double fps,
                                                           cv::Size size);

// Opens a GLFW window (OpenGL 3.3 core) that displays the images scaled to fit.
// Fails with a clear message when there is no display.
core::Result<std::unique_ptr<FrameSink>> openWindowSink(const std::string& title, cv::Size size);

}  // namespace mimic::render
