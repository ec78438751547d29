// Helpers shared by the tracker tests: decoding a clip and landmark distances.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

namespace mimic::analysis::testing {

// The first `maxFrames` frames of a video, decoded by OpenCV directly (not by the code under
// test).
inline std::vector<cv::Mat> readFrames(const std::string& path, int maxFrames = 1 << 30) {
  cv::VideoCapture capture(path);
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  while (static_cast<int>(frames.size()) < maxFrames && capture.read(frame)) {
    frames.push_back(frame.clone());
  }
  return frames;
}

inline float distance(cv::Point2f a, cv::Point2f b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace mimic::analysis::testing
