// The expression manifold as a 2D disk widget: the unit disk with its dominant directions
// labelled at the rim, the live point (radius = intensity) and its recent trail.
//
// Pure CPU drawing with OpenCV into a caller-owned region. Thread safety: free function.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace mimic::render {

struct ManifoldDirection {
  float angleRad = 0;  // direction on the disk, 0 = +x (right), counter-clockwise
  std::string label;   // e.g. "smile"
};

struct ManifoldWidgetState {
  std::vector<ManifoldDirection> directions;
  cv::Point2f point{0, 0};          // disk coordinates, |point| <= 1 is on the manifold
  std::vector<cv::Point2f> trail;   // oldest first, disk coordinates
  int nearestDirection = -1;        // highlighted label, -1 = none
};

// Draws into `canvas` (BGR, any size; the disk fits the smaller side with room for labels).
void drawManifoldWidget(const ManifoldWidgetState& state, cv::Mat& canvas);

}  // namespace mimic::render
