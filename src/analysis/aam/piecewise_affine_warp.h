// Piecewise-affine warp of a face texture between 68-point shapes on a fixed triangulation.
//
// Thesis 3.1.1: textures "are warped to a common shape (usually the mean shape)". The reference
// frame is an image in which the mean shape is drawn; every pixel inside the mesh gets its
// triangle and barycentric coordinates once, so sampling a face is one bilinear look-up per
// pixel. Grey-level only (colour images are converted with cv::COLOR_BGR2GRAY).
// Thread safety: a constructed PiecewiseAffineWarp is immutable; all methods are const and
// may be called from many threads.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace mimic::analysis {

// Landmark index triples of a fixed mesh, counter-clockwise or not (orientation is not used).
using Triangles = std::vector<std::array<int, 3>>;

// Delaunay triangulation (cv::Subdiv2D) of an interleaved 2D shape; triangles touching the
// Subdiv2D virtual outer vertices (outside the convex hull) and degenerate triangles (area
// below 1e-6 of the shape's bounding-box area) are dropped.
Triangles delaunayTriangles(const Eigen::VectorXf& shape);

// Any image (8U/32F, 1 or 3 channels, BGR) as single-channel CV_32F grey levels in [0, 255].
cv::Mat toGrey32f(const cv::Mat& image);

// Bilinear sample of a CV_32FC1 image at (x, y); coordinates are clamped to the image.
float sampleBilinear(const cv::Mat& grey32f, float x, float y);

class PiecewiseAffineWarp {
 public:
  // `referenceShapePx`: interleaved shape in pixels of a `size` image; `triangles` index it.
  // Pixel (x, y) (its centre is at integer coordinates) belongs to the first triangle that
  // contains it.
  PiecewiseAffineWarp(const Eigen::VectorXf& referenceShapePx, Triangles triangles,
                      cv::Size size);

  int numPixels() const { return static_cast<int>(pixelX_.size()); }
  cv::Size size() const { return size_; }
  const Triangles& triangles() const { return triangles_; }
  const Eigen::VectorXf& referenceShape() const { return reference_; }

  // Grey levels of `grey32f` at the points corresponding to each reference pixel when the face
  // in that image has shape `shapePx` (interleaved, same point count as the reference).
  Eigen::VectorXf sample(const cv::Mat& grey32f, const Eigen::VectorXf& shapePx) const;
  // The same without aliasing (issue 10): a face larger than the reference frame is sampled
  // from the image pyramid level (cv::pyrDown steps) whose pixels match the reference's,
  // pyramidLevelFor(rms radius of shapePx / rms radius of the reference). Training, projection
  // and the 2.5D fitter all sample this way, so they see the same smoothing.
  Eigen::VectorXf sampleAntiAliased(const cv::Mat& grey32f, const Eigen::VectorXf& shapePx) const;

  // A texture vector (numPixels values) as a reference-frame CV_32FC1 image; `background`
  // outside the mesh, except `extendPx` rings around it that continue the border values.
  cv::Mat toImage(const Eigen::VectorXf& texture, float background, int extendPx = 0) const;

  // Pixel p of the texture vector: its position in the reference image, the triangle it lies
  // in and its barycentric coordinates there (what sample() interpolates the shape with).
  int pixelX(int p) const { return pixelX_[p]; }
  int pixelY(int p) const { return pixelY_[p]; }
  int pixelTriangle(int p) const { return pixelTriangle_[p]; }
  const std::array<float, 3>& pixelBary(int p) const { return pixelBary_[p]; }

 private:
  Eigen::VectorXf reference_;
  Triangles triangles_;
  cv::Size size_;
  std::vector<int> pixelX_, pixelY_, pixelTriangle_;
  std::vector<std::array<float, 3>> pixelBary_;
};

// RMS distance of an interleaved 2D shape's points from their centroid.
float rmsRadius(const Eigen::VectorXf& shape);

// Pyramid level for sampling a face at `imagePxPerReferencePx`: round(log2(ratio)), in [0, 4].
int pyramidLevelFor(float imagePxPerReferencePx);

// Grows the valid region (`mask` != 0, CV_8UC1) of a CV_32FC1 image by `pixels` rings, each new
// pixel taking the mean of its valid 8-neighbours; `mask` is updated. Keeps bilinear samples
// on a face border from mixing in the background.
void extendBorder(cv::Mat& image32f, cv::Mat& mask, int pixels);

// Forward rendering: warps `source32f` (CV_32FC1), whose face has shape `sourceShape`, so that
// the face takes shape `targetShape` in a new CV_32FC1 image of `targetSize`. Pixels outside
// the target mesh get `background`. Used for thumbnails and to render synthetic test faces.
cv::Mat warpImageToShape(const cv::Mat& source32f, const Eigen::VectorXf& sourceShape,
                         const Triangles& triangles, const Eigen::VectorXf& targetShape,
                         cv::Size targetSize, float background);

}  // namespace mimic::analysis
