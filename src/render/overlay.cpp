#include "render/overlay.h"

#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace mimic::render {
namespace {

// iBUG 68 contours as [first, last] index ranges; `closed` joins last to first.
struct Contour {
  int first, last;
  bool closed;
};
constexpr Contour kContours[] = {
    {0, 16, false},   // jaw
    {17, 21, false},  // right brow (subject's)
    {22, 26, false},  // left brow
    {27, 30, false},  // nose bridge
    {30, 35, false},  // lower nose (closed through 30-35 below)
    {36, 41, true},   // right eye
    {42, 47, true},   // left eye
    {48, 59, true},   // outer lips
    {60, 67, true},   // inner lips
};

// OpenCV draws at the float pixel the analysis measured (rounded to int by cv::Point, as before).
cv::Point2f px(const Eigen::Vector2d& p) { return analysis::toPoint2f(p); }

}  // namespace

void drawLandmarkOverlay(const cv::Mat& frame, const analysis::FaceFit& face,
                         const HudInfo& hud, cv::Mat& canvas, bool drawStatus) {
  frame.copyTo(canvas);
  const double scale = std::max(1.0, canvas.cols / 640.0);
  const int thickness = std::max(1, static_cast<int>(scale));
  const bool ok = face.ok();
  if (ok) {
    const cv::Scalar line(80, 200, 255), dot(40, 255, 40);
    for (const Contour& c : kContours) {
      for (int i = c.first; i < c.last; ++i)
        cv::line(canvas, px(face.landmarksPx[i]), px(face.landmarksPx[i + 1]), line, thickness,
                 cv::LINE_AA);
      if (c.closed)
        cv::line(canvas, px(face.landmarksPx[c.last]), px(face.landmarksPx[c.first]), line,
                 thickness, cv::LINE_AA);
    }
    cv::line(canvas, px(face.landmarksPx[35]), px(face.landmarksPx[30]), line, thickness,
             cv::LINE_AA);
    for (const Eigen::Vector2d& p : face.landmarksPx)
      cv::circle(canvas, px(p), thickness + 1, dot, cv::FILLED, cv::LINE_AA);
  }
  if (!drawStatus) return;
  char text[160];
  std::snprintf(text, sizeof text, "%s  %.1f fps%s", ok ? "tracking" : "face lost", hud.fps,
                hud.latencyMs >= 0 ? "" : "");
  std::string line = text;
  if (hud.latencyMs >= 0) {
    std::snprintf(text, sizeof text, "  latency %.0f ms", hud.latencyMs);
    line += text;
  }
  const int baseline = static_cast<int>(22 * scale);
  cv::putText(canvas, line, {8, baseline}, cv::FONT_HERSHEY_SIMPLEX, 0.55 * scale,
              cv::Scalar(0, 0, 0), thickness + 2, cv::LINE_AA);
  cv::putText(canvas, line, {8, baseline}, cv::FONT_HERSHEY_SIMPLEX, 0.55 * scale,
              ok ? cv::Scalar(255, 255, 255) : cv::Scalar(80, 80, 255), thickness, cv::LINE_AA);
}

}  // namespace mimic::render
