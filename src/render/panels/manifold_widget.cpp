#include "render/panels/manifold_widget.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mimic::render {
namespace {

constexpr int kShift = 4;  // sub-pixel drawing: coordinates in 1/16 px
cv::Point fx(cv::Point2f p) { return {cvRound(p.x * 16), cvRound(p.y * 16)}; }

void centredText(cv::Mat& canvas, const std::string& text, cv::Point2f at, double scale,
                 cv::Scalar colour) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::putText(canvas, text, {cvRound(at.x - size.width / 2.0f), cvRound(at.y + size.height / 2.0f)},
              cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

DiskGeometry diskGeometry(cv::Size canvas) {
  return {{canvas.width / 2.0f, canvas.height / 2.0f}, std::min(canvas.width, canvas.height) * 0.36f};
}

void drawManifoldWidget(const ManifoldWidgetState& s, cv::Mat& canvas) {
  canvas.setTo(cv::Scalar(28, 24, 22));
  const DiskGeometry g = diskGeometry(canvas.size());
  const float r = g.radius;
  const double textScale = std::clamp(canvas.rows / 600.0, 0.36, 0.6);
  cv::circle(canvas, fx(g.centre), cvRound(r * 16), {70, 64, 60}, 1, cv::LINE_AA, kShift);
  cv::circle(canvas, fx(g.centre), cvRound(r * 8), {50, 46, 44}, 1, cv::LINE_AA, kShift);
  if (s.directions.empty()) {
    centredText(canvas, "no person model", g.centre, textScale, {120, 112, 105});
    centredText(canvas, "(--person m.model)", g.centre + cv::Point2f(0, 20 * textScale / 0.42f),
                textScale * 0.9, {100, 94, 90});
    return;
  }
  for (size_t i = 0; i < s.directions.size(); ++i) {
    const auto& d = s.directions[i];
    const cv::Point2f u(std::cos(d.angleRad), std::sin(d.angleRad));
    const bool hot = static_cast<int>(i) == s.nearestDirection;
    const cv::Scalar colour = hot ? cv::Scalar(80, 200, 255) : cv::Scalar(120, 112, 105);
    cv::line(canvas, fx(g.centre), fx(g.toPixel(u)), colour, 1, cv::LINE_AA, kShift);
    int base = 0;
    const cv::Size text = cv::getTextSize(d.label, cv::FONT_HERSHEY_SIMPLEX, textScale, 1, &base);
    cv::Point2f at = g.toPixel(u * 1.12f);
    at.x -= text.width * (0.5f - 0.5f * u.x);
    at.y += text.height * (0.5f + 0.5f * u.y) - 2;
    // Keep the label inside the canvas (small widgets: labels at the sides would be cut).
    at.x = std::clamp(at.x, 2.0f, std::max(2.0f, canvas.cols - text.width - 2.0f));
    at.y = std::clamp(at.y, text.height + 2.0f, canvas.rows - 2.0f);
    cv::putText(canvas, d.label, at, cv::FONT_HERSHEY_SIMPLEX, textScale, colour, 1, cv::LINE_AA);
  }
  for (size_t i = 1; i < s.trail.size(); ++i) {
    const float age = static_cast<float>(i) / s.trail.size();
    cv::line(canvas, fx(g.toPixel(s.trail[i - 1])), fx(g.toPixel(s.trail[i])),
             cv::Scalar(60 + 140 * age, 120 + 60 * age, 60), 2, cv::LINE_AA, kShift);
  }
  if (s.hasPoint) {
    const cv::Point p = fx(g.toPixel(s.point));
    const int radius = std::max(4, cvRound(r / 14)) * 16;
    cv::circle(canvas, p, radius, {60, 220, 255}, -1, cv::LINE_AA, kShift);
    cv::circle(canvas, p, radius, {20, 20, 20}, 1, cv::LINE_AA, kShift);
    if (s.dragging)
      cv::circle(canvas, p, radius * 2, {255, 255, 255}, 2, cv::LINE_AA, kShift);
  }
  if (!s.caption.empty())
    centredText(canvas, s.caption, {g.centre.x, std::min(canvas.rows - 10.0f, g.centre.y + r * 1.32f)},
                textScale * 1.1, {220, 220, 220});
}

}  // namespace mimic::render
