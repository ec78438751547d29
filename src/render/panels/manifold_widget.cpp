#include "render/panels/manifold_widget.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mimic::render {

void drawManifoldWidget(const ManifoldWidgetState& s, cv::Mat& canvas) {
  canvas.setTo(cv::Scalar(28, 24, 22));
  const cv::Point2f c(canvas.cols / 2.0f, canvas.rows / 2.0f);
  const float r = std::min(canvas.cols, canvas.rows) * 0.36f;
  auto toPx = [&](cv::Point2f p) { return cv::Point2f(c.x + p.x * r, c.y - p.y * r); };
  const int kShift = 4;  // sub-pixel drawing
  auto fx = [&](cv::Point2f p) { return cv::Point(cvRound(p.x * 16), cvRound(p.y * 16)); };
  cv::circle(canvas, fx(c), cvRound(r * 16), {70, 64, 60}, 1, cv::LINE_AA, kShift);
  cv::circle(canvas, fx(c), cvRound(r * 8), {50, 46, 44}, 1, cv::LINE_AA, kShift);
  for (size_t i = 0; i < s.directions.size(); ++i) {
    const auto& d = s.directions[i];
    const cv::Point2f u(std::cos(d.angleRad), std::sin(d.angleRad));
    const bool hot = static_cast<int>(i) == s.nearestDirection;
    const cv::Scalar colour = hot ? cv::Scalar(80, 200, 255) : cv::Scalar(120, 112, 105);
    cv::line(canvas, fx(c), fx(toPx(u)), colour, 1, cv::LINE_AA, kShift);
    int base = 0;
    const cv::Size text = cv::getTextSize(d.label, cv::FONT_HERSHEY_SIMPLEX, 0.42, 1, &base);
    cv::Point2f at = toPx(u * 1.12f);
    at.x -= text.width * (0.5f - 0.5f * u.x);
    at.y += text.height * (0.5f + 0.5f * u.y) - 2;
    cv::putText(canvas, d.label, at, cv::FONT_HERSHEY_SIMPLEX, 0.42, colour, 1, cv::LINE_AA);
  }
  for (size_t i = 1; i < s.trail.size(); ++i) {
    const float age = static_cast<float>(i) / s.trail.size();
    cv::line(canvas, fx(toPx(s.trail[i - 1])), fx(toPx(s.trail[i])),
             cv::Scalar(60 + 140 * age, 120 + 60 * age, 60), 2, cv::LINE_AA, kShift);
  }
  cv::circle(canvas, fx(toPx(s.point)), 6 * 16, {60, 220, 255}, -1, cv::LINE_AA, kShift);
  cv::circle(canvas, fx(toPx(s.point)), 6 * 16, {20, 20, 20}, 1, cv::LINE_AA, kShift);
}

}  // namespace mimic::render
