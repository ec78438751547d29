// Draws tracking results over a camera frame (the "replay" overlay view).
//
// Pure CPU drawing with OpenCV into a caller-owned image; no allocation when `canvas` already
// has the frame's size and type. Thread safety: free functions, no shared state.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>

#include "analysis/fitting/face_fit.h"

namespace mimic::render {

struct HudInfo {
  double fps = 0;          // processed frames per second (smoothed)
  double latencyMs = -1;   // capture-to-display latency, -1 when unknown
  std::string source;      // what is playing
};

// Copies `frame` into `canvas` and draws the 68 landmarks joined along the iBUG contours
// (jaw, brows, nose, eyes, lips), and (drawStatus) the tracker status and the HUD line.
void drawLandmarkOverlay(const cv::Mat& frame, const analysis::FaceFit& face,
                         const HudInfo& hud, cv::Mat& canvas, bool drawStatus = true);

}  // namespace mimic::render
