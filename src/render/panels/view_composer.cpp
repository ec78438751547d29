#include "render/panels/view_composer.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace mimic::render {
namespace {

// Scales `src` to fit `dst` (letterboxed, aspect kept).
void fitInto(const cv::Mat& src, cv::Mat dst, cv::Mat& scratch) {
  dst.setTo(cv::Scalar(18, 16, 15));
  const double s = std::min(double(dst.cols) / src.cols, double(dst.rows) / src.rows);
  const cv::Size size(std::max(1, int(src.cols * s)), std::max(1, int(src.rows * s)));
  const cv::Rect at((dst.cols - size.width) / 2, (dst.rows - size.height) / 2, size.width, size.height);
  if (size == src.size()) {
    src.copyTo(dst(at));
  } else {
    cv::resize(src, scratch, size, 0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    scratch.copyTo(dst(at));
  }
}

}  // namespace

void ViewComposer::compose(const ViewInput& in, cv::Mat& out) {
  out.create(size_, CV_8UC3);
  cv::Mat camera = out(cameraRect()), avatar = out(avatarRect());
  if (in.cameraBgr && !in.cameraBgr->empty()) {
    if (in.face) {
      drawLandmarkOverlay(*in.cameraBgr, *in.face, HudInfo{}, overlay_);
      fitInto(overlay_, camera, scaled_);
    } else {
      fitInto(*in.cameraBgr, camera, scaled_);
    }
  } else {
    camera.setTo(cv::Scalar(18, 16, 15));
    cv::putText(camera, "no camera", {20, camera.rows / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.8,
                {120, 120, 120}, 2, cv::LINE_AA);
  }
  if (in.avatarBgr && !in.avatarBgr->empty()) fitInto(*in.avatarBgr, avatar, scaled_);
  else avatar.setTo(cv::Scalar(30, 26, 24));
  if (in.manifold) {
    const int side = std::min(size_.height / 3, size_.width / 4);
    const cv::Rect r(8, size_.height - side - 8, side, side);
    widget_.create(side, side, CV_8UC3);
    drawManifoldWidget(*in.manifold, widget_);
    cv::addWeighted(widget_, 0.88, out(r), 0.12, 0, out(r));
    cv::rectangle(out, r, {90, 84, 80}, 1);
  }
  cv::line(out, {size_.width / 2, 0}, {size_.width / 2, size_.height}, {60, 56, 52}, 1);
  char hud[256];
  std::snprintf(hud, sizeof hud, "%.1f fps   latency %s   tracker: %s   %s", in.hud.fps,
                in.hud.latencyMs >= 0 ? (std::to_string(int(in.hud.latencyMs + 0.5)) + " ms").c_str() : "n/a",
                in.trackerStatus.empty() ? "-" : in.trackerStatus.c_str(), in.hud.source.c_str());
  cv::rectangle(out, {0, 0, size_.width, 26}, {0, 0, 0}, -1);
  cv::putText(out, hud, {10, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {230, 230, 230}, 1, cv::LINE_AA);
}

}  // namespace mimic::render
