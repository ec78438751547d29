// The composed view, one BGR image:
//   kImitate: camera frame with the fitted landmark mesh (left half), the avatar (right half),
//             the manifold disk widget as an inset at the bottom-left of the camera panel;
//   kRead:    camera frame (left half), the manifold disk widget large (right half).
// Optional: an inset with the person's face synthesised at the disk point (interactive
// control, thesis 4.3.3) next to the widget; a HUD line at the top; a help box listing the
// keyboard shortcuts. Panels can be hidden (ViewToggles); hidden panels stay dark with a hint.
//
// CPU composition; the avatar image comes from AvatarRenderer (GL). Requirements: none beyond
// valid images. Thread safety: none (scratch images are members); no allocation per frame
// once the scratch images have their sizes.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "analysis/fitting/face_fit.h"
#include "render/overlay.h"
#include "render/panels/manifold_widget.h"

namespace mimic::render {

enum class ViewLayout { kImitate, kRead };

struct ViewToggles {
  bool camera = true, landmarks = true, avatar = true, manifold = true, hud = true, help = false;
};

struct ViewInput {
  const cv::Mat* cameraBgr = nullptr;             // may be null (panel shows "no camera")
  const analysis::FaceFit* face = nullptr;
  const cv::Mat* avatarBgr = nullptr;             // rendered avatar, any size (scaled to fit)
  const ManifoldWidgetState* manifold = nullptr;  // null hides the widget
  HudInfo hud;
  std::string trackerStatus;  // e.g. "tracking", "lost"
  const cv::Mat* faceInset = nullptr;             // synthesised face at the disk point
  const std::vector<std::string>* helpLines = nullptr;  // drawn when toggles.help
  ViewToggles toggles;
};

class ViewComposer {
 public:
  explicit ViewComposer(cv::Size size, ViewLayout layout = ViewLayout::kImitate)
      : size_(size), layout_(layout) {}
  static constexpr int kHudHeight = 26;  // the HUD strip across the top of the view
  cv::Size size() const { return size_; }
  ViewLayout layout() const { return layout_; }
  // Where each panel goes, so the caller renders the avatar at exactly that size and maps
  // mouse positions onto the disk (diskGeometry(manifoldRect().size()) inside that rect).
  cv::Rect cameraRect() const { return {0, 0, size_.width / 2, size_.height}; }
  cv::Rect avatarRect() const { return {size_.width / 2, 0, size_.width - size_.width / 2, size_.height}; }
  cv::Rect manifoldRect() const;
  cv::Rect faceInsetRect() const;
  void compose(const ViewInput& in, cv::Mat& out);

 private:
  cv::Size size_;
  ViewLayout layout_;
  cv::Mat overlay_, scaled_, widget_;
};

}  // namespace mimic::render
