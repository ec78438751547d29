// The composed view: camera frame with the fitted landmark mesh (left), the avatar (right), the
// manifold disk widget (bottom-left corner, over the camera panel) and a HUD line (top).
//
// CPU composition into one BGR image; the avatar image comes from AvatarRenderer (GL), so a
// composer is used on the GL context's thread. Requirements: `out` is allocated by the caller
// or reallocated here to `size`. Thread safety: none (scratch images are members).
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>

#include "analysis/face_observation.h"
#include "render/overlay.h"
#include "render/panels/manifold_widget.h"

namespace mimic::render {

struct ViewInput {
  const cv::Mat* cameraBgr = nullptr;             // may be null (panel shows "no camera")
  const analysis::FaceObservation* face = nullptr;
  const cv::Mat* avatarBgr = nullptr;             // rendered avatar, any size (scaled to fit)
  const ManifoldWidgetState* manifold = nullptr;  // null hides the widget
  HudInfo hud;
  std::string trackerStatus;  // e.g. "tracking", "lost"
};

class ViewComposer {
 public:
  explicit ViewComposer(cv::Size size) : size_(size) {}
  cv::Size size() const { return size_; }
  // Where the avatar panel goes, so the caller can render the avatar at exactly that size.
  cv::Rect avatarRect() const { return {size_.width / 2, 0, size_.width - size_.width / 2, size_.height}; }
  cv::Rect cameraRect() const { return {0, 0, size_.width / 2, size_.height}; }
  void compose(const ViewInput& in, cv::Mat& out);

 private:
  cv::Size size_;
  cv::Mat overlay_, scaled_, widget_;
};

}  // namespace mimic::render
