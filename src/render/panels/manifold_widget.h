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
  bool hasPoint = true;             // false: no reading (face lost), the point is not drawn
  bool dragging = false;            // the user holds the point (drawn as a ring)
  std::string caption;              // drawn under the disk, e.g. "joy  0.72"
};

// The disk's centre and radius in a canvas of `size` (what drawManifoldWidget uses).
struct DiskGeometry {
  cv::Point2f centre;
  float radius = 0;
  cv::Point2f toPixel(cv::Point2f disk) const { return {centre.x + disk.x * radius, centre.y - disk.y * radius}; }
  cv::Point2f toDisk(cv::Point2f px) const { return {(px.x - centre.x) / radius, (centre.y - px.y) / radius}; }
};
DiskGeometry diskGeometry(cv::Size canvas);

// Draws into `canvas` (BGR, any size; the disk fits the smaller side with room for labels).
// With no directions (no person model) the disk says so.
void drawManifoldWidget(const ManifoldWidgetState& state, cv::Mat& canvas);

}  // namespace mimic::render
