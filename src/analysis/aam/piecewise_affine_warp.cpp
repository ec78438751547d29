#include "analysis/aam/piecewise_affine_warp.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mimic::analysis {

namespace {

struct Tri {
  float x0, y0, x1, y1, x2, y2;
  float det() const { return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0); }
  // Barycentric coordinates of (x, y); false when the triangle is degenerate.
  bool bary(float x, float y, std::array<float, 3>& w) const {
    const float d = det();
    if (std::abs(d) < 1e-12f) return false;
    w[1] = ((x - x0) * (y2 - y0) - (x2 - x0) * (y - y0)) / d;
    w[2] = ((x1 - x0) * (y - y0) - (x - x0) * (y1 - y0)) / d;
    w[0] = 1.f - w[1] - w[2];
    return true;
  }
};

Tri triOf(const Eigen::VectorXf& s, const std::array<int, 3>& t) {
  return {s(2 * t[0]), s(2 * t[0] + 1), s(2 * t[1]), s(2 * t[1] + 1), s(2 * t[2]),
          s(2 * t[2] + 1)};
}

constexpr float kInsideTolerance = -1e-4f;  // keeps pixels exactly on shared edges

}  // namespace

Triangles delaunayTriangles(const Eigen::VectorXf& shape) {
  assert(shape.size() >= 6 && shape.size() % 2 == 0);
  const int n = static_cast<int>(shape.size() / 2);
  float minX = shape(0), maxX = shape(0), minY = shape(1), maxY = shape(1);
  for (int i = 0; i < n; ++i) {
    minX = std::min(minX, shape(2 * i));
    maxX = std::max(maxX, shape(2 * i));
    minY = std::min(minY, shape(2 * i + 1));
    maxY = std::max(maxY, shape(2 * i + 1));
  }
  const float w = maxX - minX, h = maxY - minY;
  cv::Subdiv2D subdiv(cv::Rect2f(minX - w, minY - h, 3 * w, 3 * h));
  std::vector<int> vertexToPoint;  // Subdiv2D vertex id -> landmark index
  for (int i = 0; i < n; ++i) {
    const int id = subdiv.insert(cv::Point2f(shape(2 * i), shape(2 * i + 1)));
    if (id >= static_cast<int>(vertexToPoint.size())) vertexToPoint.resize(id + 1, -1);
    if (vertexToPoint[id] < 0) vertexToPoint[id] = i;
  }
  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  Triangles out;
  const float minArea = 1e-6f * w * h;
  for (const cv::Vec6f& t : list) {
    std::array<int, 3> idx{};
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      int edge = 0, vertex = 0;
      const int where = subdiv.locate(cv::Point2f(t[2 * k], t[2 * k + 1]), edge, vertex);
      ok = where == cv::Subdiv2D::PTLOC_VERTEX && vertex < static_cast<int>(vertexToPoint.size()) &&
           vertexToPoint[vertex] >= 0;
      if (ok) idx[k] = vertexToPoint[vertex];
    }
    if (!ok || idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;
    if (std::abs(triOf(shape, idx).det()) * 0.5f < minArea) continue;
    out.push_back(idx);
  }
  return out;
}

cv::Mat toGrey32f(const cv::Mat& image) {
  assert(!image.empty());
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  else
    grey = image;
  cv::Mat out;
  grey.convertTo(out, CV_32F);
  return out;
}

float sampleBilinear(const cv::Mat& img, float x, float y) {
  x = std::clamp(x, 0.f, static_cast<float>(img.cols - 1));
  y = std::clamp(y, 0.f, static_cast<float>(img.rows - 1));
  const int x0 = std::min(static_cast<int>(x), img.cols - 2 < 0 ? 0 : img.cols - 2);
  const int y0 = std::min(static_cast<int>(y), img.rows - 2 < 0 ? 0 : img.rows - 2);
  const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
  const float fx = x - x0, fy = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

PiecewiseAffineWarp::PiecewiseAffineWarp(const Eigen::VectorXf& referenceShapePx,
                                         Triangles triangles, cv::Size size)
    : reference_(referenceShapePx), triangles_(std::move(triangles)), size_(size) {
  std::vector<int> owner(static_cast<size_t>(size.area()), -1);
  std::vector<std::array<float, 3>> bary(owner.size());
  for (int ti = 0; ti < static_cast<int>(triangles_.size()); ++ti) {
    const Tri t = triOf(reference_, triangles_[ti]);
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({t.x0, t.x1, t.x2}))));
    const int x1 = std::min(size.width - 1, static_cast<int>(std::ceil(std::max({t.x0, t.x1, t.x2}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({t.y0, t.y1, t.y2}))));
    const int y1 = std::min(size.height - 1, static_cast<int>(std::ceil(std::max({t.y0, t.y1, t.y2}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const size_t i = static_cast<size_t>(y) * size.width + x;
        std::array<float, 3> w;
        if (owner[i] >= 0 || !t.bary(static_cast<float>(x), static_cast<float>(y), w)) continue;
        if (w[0] < kInsideTolerance || w[1] < kInsideTolerance || w[2] < kInsideTolerance) continue;
        owner[i] = ti;
        bary[i] = w;
      }
  }
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const size_t i = static_cast<size_t>(y) * size.width + x;
      if (owner[i] < 0) continue;
      pixelX_.push_back(x);
      pixelY_.push_back(y);
      pixelTriangle_.push_back(owner[i]);
      pixelBary_.push_back(bary[i]);
    }
}

Eigen::VectorXf PiecewiseAffineWarp::sample(const cv::Mat& grey32f,
                                            const Eigen::VectorXf& shapePx) const {
  assert(grey32f.type() == CV_32FC1 && "PiecewiseAffineWarp::sample: need CV_32FC1");
  assert(shapePx.size() == reference_.size());
  Eigen::VectorXf out(numPixels());
  for (int p = 0; p < numPixels(); ++p) {
    const std::array<int, 3>& t = triangles_[pixelTriangle_[p]];
    const std::array<float, 3>& w = pixelBary_[p];
    const float x = w[0] * shapePx(2 * t[0]) + w[1] * shapePx(2 * t[1]) + w[2] * shapePx(2 * t[2]);
    const float y = w[0] * shapePx(2 * t[0] + 1) + w[1] * shapePx(2 * t[1] + 1) +
                    w[2] * shapePx(2 * t[2] + 1);
    out(p) = sampleBilinear(grey32f, x, y);
  }
  return out;
}

Eigen::VectorXf PiecewiseAffineWarp::sampleAntiAliased(const cv::Mat& grey32f,
                                                       const Eigen::VectorXf& shapePx) const {
  const int level = pyramidLevelFor(rmsRadius(shapePx) / rmsRadius(reference_));
  if (level == 0) return sample(grey32f, shapePx);
  cv::Mat img = grey32f;
  for (int l = 0; l < level && img.cols >= 4 && img.rows >= 4; ++l) {
    cv::Mat down;
    cv::pyrDown(img, down);
    img = down;
  }
  return sample(img, shapePx / static_cast<float>(1 << level));
}

float rmsRadius(const Eigen::VectorXf& s) {
  const Eigen::Index n = s.size() / 2;
  double cx = 0, cy = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    cx += s(2 * i);
    cy += s(2 * i + 1);
  }
  cx /= n;
  cy /= n;
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) sum += std::pow(s(2 * i) - cx, 2) + std::pow(s(2 * i + 1) - cy, 2);
  return static_cast<float>(std::sqrt(sum / n));
}

int pyramidLevelFor(float ratio) {
  const int level = static_cast<int>(std::lround(std::log2(std::max(ratio, 1e-3f))));
  return std::clamp(level, 0, 4);
}

cv::Mat PiecewiseAffineWarp::toImage(const Eigen::VectorXf& texture, float background,
                                     int extendPx) const {
  assert(texture.size() == numPixels());
  cv::Mat img(size_, CV_32FC1, cv::Scalar(background));
  cv::Mat mask(size_, CV_8UC1, cv::Scalar(0));
  for (int p = 0; p < numPixels(); ++p) {
    img.at<float>(pixelY_[p], pixelX_[p]) = texture(p);
    mask.at<uint8_t>(pixelY_[p], pixelX_[p]) = 1;
  }
  extendBorder(img, mask, extendPx);
  return img;
}

void extendBorder(cv::Mat& image, cv::Mat& mask, int pixels) {
  assert(image.type() == CV_32FC1 && mask.type() == CV_8UC1 && image.size() == mask.size());
  for (int ring = 0; ring < pixels; ++ring) {
    cv::Mat newMask = mask.clone();
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x) {
        if (mask.at<uint8_t>(y, x)) continue;
        float sum = 0.f;
        int count = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = x + dx, v = y + dy;
            if (u < 0 || v < 0 || u >= image.cols || v >= image.rows || !mask.at<uint8_t>(v, u))
              continue;
            sum += image.at<float>(v, u);
            ++count;
          }
        if (count == 0) continue;
        image.at<float>(y, x) = sum / count;
        newMask.at<uint8_t>(y, x) = 1;
      }
    mask = newMask;
  }
}

cv::Mat warpImageToShape(const cv::Mat& source32f, const Eigen::VectorXf& sourceShape,
                         const Triangles& triangles, const Eigen::VectorXf& targetShape,
                         cv::Size targetSize, float background) {
  assert(source32f.type() == CV_32FC1 && sourceShape.size() == targetShape.size());
  cv::Mat out(targetSize, CV_32FC1, cv::Scalar(background));
  cv::Mat written(targetSize, CV_8UC1, cv::Scalar(0));
  for (const auto& idx : triangles) {
    const Tri dst = triOf(targetShape, idx);
    const Tri src = triOf(sourceShape, idx);
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({dst.x0, dst.x1, dst.x2}))));
    const int x1 = std::min(targetSize.width - 1,
                            static_cast<int>(std::ceil(std::max({dst.x0, dst.x1, dst.x2}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({dst.y0, dst.y1, dst.y2}))));
    const int y1 = std::min(targetSize.height - 1,
                            static_cast<int>(std::ceil(std::max({dst.y0, dst.y1, dst.y2}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        if (written.at<uint8_t>(y, x)) continue;
        std::array<float, 3> w;
        if (!dst.bary(static_cast<float>(x), static_cast<float>(y), w)) continue;
        if (w[0] < kInsideTolerance || w[1] < kInsideTolerance || w[2] < kInsideTolerance) continue;
        const float sx = w[0] * src.x0 + w[1] * src.x1 + w[2] * src.x2;
        const float sy = w[0] * src.y0 + w[1] * src.y1 + w[2] * src.y2;
        out.at<float>(y, x) = sampleBilinear(source32f, sx, sy);
        written.at<uint8_t>(y, x) = 1;
      }
  }
  return out;
}

}  // namespace mimic::analysis
