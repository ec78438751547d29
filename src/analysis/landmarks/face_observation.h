// Per-frame result of the landmark tracker: 68 iBUG points or "lost".
#pragma once

#include <cstdint>
#include <opencv2/core/types.hpp>

#include "analysis/landmarks/shape68.h"

namespace mimic::analysis {

enum class TrackStatus { kOk, kLost };

struct FaceObservation {
  int64_t seq = 0;
  int64_t timestampUs = 0;
  TrackStatus status = TrackStatus::kLost;
  Shape68 landmarksPx = zeroShape68();  // image pixels; valid when kOk
  cv::Rect2f faceBoxPx;       // box the shape predictor was run on; valid when kOk
  bool detectorRan = false;   // the face detector ran on this frame (vs. tracking only)
  int facesDetected = 0;      // faces the detector saw when it ran (0 otherwise)
};

}  // namespace mimic::analysis
