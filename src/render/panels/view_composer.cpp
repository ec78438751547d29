#include "render/panels/view_composer.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace mimic::render {
namespace {

const cv::Scalar kPanelBackground(18, 16, 15);

// Scales `src` to fit `dst` (letterboxed, aspect kept).
void fitInto(const cv::Mat& src, cv::Mat dst, cv::Mat& scratch) {
  dst.setTo(kPanelBackground);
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

void emptyPanel(cv::Mat panel, const char* text) {
  panel.setTo(kPanelBackground);
  cv::putText(panel, text, {20, panel.rows / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {120, 120, 120}, 1,
              cv::LINE_AA);
}

void drawHelp(const std::vector<std::string>& lines, cv::Mat& out) {
  const int lineHeight = 22, width = 420;
  const int height = lineHeight * static_cast<int>(lines.size()) + 24;
  const cv::Rect box((out.cols - width) / 2, std::max(30, (out.rows - height) / 2), width,
                     std::min(height, out.rows - 40));
  cv::Mat roi = out(box);
  roi.convertTo(roi, -1, 0.25, 0);  // darken what is behind
  cv::rectangle(out, box, {150, 150, 150}, 1);
  for (size_t i = 0; i < lines.size(); ++i)
    cv::putText(out, lines[i], {box.x + 16, box.y + 28 + lineHeight * static_cast<int>(i)},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, {235, 235, 235}, 1, cv::LINE_AA);
}

}  // namespace

cv::Rect ViewComposer::manifoldRect() const {
  if (layout_ == ViewLayout::kRead) return avatarRect();
  const int side = std::min(size_.height / 3, size_.width / 4);
  return {8, size_.height - side - 8, side, side};
}

cv::Rect ViewComposer::faceInsetRect() const {
  const cv::Rect disk = manifoldRect();
  if (layout_ == ViewLayout::kRead) {
    const int side = disk.height / 3;
    return {disk.x + disk.width - side - 8, disk.y + disk.height - side - 8, side, side};
  }
  return {disk.x + disk.width + 8, disk.y, disk.height, disk.height};
}

void ViewComposer::compose(const ViewInput& in, cv::Mat& out) {
  out.create(size_, CV_8UC3);
  const ViewToggles& t = in.toggles;
  cv::Mat camera = out(cameraRect()), right = out(avatarRect());
  if (!t.camera) {
    emptyPanel(camera, "camera hidden [c]");
  } else if (in.cameraBgr && !in.cameraBgr->empty()) {
    if (in.face && t.landmarks) {
      drawLandmarkOverlay(*in.cameraBgr, *in.face, HudInfo{}, overlay_, /*drawStatus=*/false);
      fitInto(overlay_, camera, scaled_);
    } else {
      fitInto(*in.cameraBgr, camera, scaled_);
    }
  } else {
    emptyPanel(camera, "no camera");
  }
  if (layout_ == ViewLayout::kImitate) {
    if (!t.avatar) emptyPanel(right, "avatar hidden [a]");
    else if (in.avatarBgr && !in.avatarBgr->empty()) fitInto(*in.avatarBgr, right, scaled_);
    else emptyPanel(right, "no avatar");
  }
  if (in.manifold && t.manifold) {
    const cv::Rect r = manifoldRect();
    widget_.create(r.size(), CV_8UC3);
    drawManifoldWidget(*in.manifold, widget_);
    if (layout_ == ViewLayout::kImitate) {
      cv::addWeighted(widget_, 0.88, out(r), 0.12, 0, out(r));
      cv::rectangle(out, r, {90, 84, 80}, 1);
    } else {
      widget_.copyTo(out(r));
    }
    if (in.faceInset && !in.faceInset->empty()) {
      const cv::Rect f = faceInsetRect();
      fitInto(*in.faceInset, out(f), scaled_);
      cv::rectangle(out, f, {90, 84, 80}, 1);
    }
  } else if (layout_ == ViewLayout::kRead) {
    emptyPanel(right, "manifold hidden [m]");
  }
  cv::line(out, {size_.width / 2, 0}, {size_.width / 2, size_.height}, {60, 56, 52}, 1);
  if (t.hud) {
    char hud[256];
    std::snprintf(hud, sizeof hud, "%.1f fps   latency %s   tracker: %s   %s   [?] help", in.hud.fps,
                  in.hud.latencyMs >= 0 ? (std::to_string(int(in.hud.latencyMs + 0.5)) + " ms").c_str() : "n/a",
                  in.trackerStatus.empty() ? "-" : in.trackerStatus.c_str(), in.hud.source.c_str());
    cv::rectangle(out, {0, 0, size_.width, kHudHeight}, {0, 0, 0}, -1);
    cv::putText(out, hud, {10, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {230, 230, 230}, 1, cv::LINE_AA);
  }
  if (t.help && in.helpLines) drawHelp(*in.helpLines, out);
}

}  // namespace mimic::render
