// A captured image with its identity and timing; the datum that leaves the capture stage.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>

namespace mimic::capture {

struct Frame {
  int64_t seq = 0;          // 0-based index in source order (gaps = frames the source lost)
  int64_t timestampUs = 0;  // capture time: driver CLOCK_MONOTONIC stamp (V4L2), media time (file)
  int64_t arrivalUs = 0;    // CLOCK_MONOTONIC when the source handed the frame out
  cv::Mat bgr;              // CV_8UC3, owned by this frame
};

// Frames are shared read-only between stages once captured.
using FramePtr = std::shared_ptr<const Frame>;

}  // namespace mimic::capture
