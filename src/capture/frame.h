// A captured image with its identity and timing; the datum that leaves the capture stage.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>

#include "capture/pixel_lease.h"

namespace mimic::capture {

struct Frame {
  // The hold on bgr's pooled image (pixel_lease.h; empty when it is not pooled). First, so it is
  // destroyed last: the pool sees the image free only after bgr's header is gone.
  PixelLease lease;
  int64_t seq = 0;          // 0-based index in source order (gaps = frames the source lost)
  int64_t timestampUs = 0;  // capture time: driver CLOCK_MONOTONIC stamp (V4L2), media time (file)
  int64_t arrivalUs = 0;    // CLOCK_MONOTONIC when the source handed the frame out
  cv::Mat bgr;              // CV_8UC3, owned by this frame (a copy kept beyond the frame must
                            // be a clone: a pooled image is reused once the lease is gone)
};

// Frames are shared read-only between stages once captured.
using FramePtr = std::shared_ptr<const Frame>;

}  // namespace mimic::capture
