#include "analysis/aam/aam_model.h"

#include "analysis/aam/reference_frame.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mimic::analysis {

Eigen::VectorXf framePixels(const AamModelData& d, const Eigen::VectorXf& s) {
  Eigen::VectorXf out(s.size());
  for (Eigen::Index i = 0; i + 1 < s.size(); i += 2) {
    out(i) = s(i) * d.frameScale + d.frameOffset.x;
    out(i + 1) = s(i + 1) * d.frameScale + d.frameOffset.y;
  }
  return out;
}

namespace {

PiecewiseAffineWarp makeWarp(const AamModelData& d) {
  assert(d.shape.mean.size() == 2 * kNumLandmarks && "AamModel: shape mean must have 136 values");
  return PiecewiseAffineWarp(framePixels(d, d.shape.mean), d.triangles, d.frameSize);
}

}  // namespace

Eigen::VectorXf normaliseTexture(const Eigen::VectorXf& grey, float* mean, float* stddev) {
  const float m = grey.mean();
  const float var = (grey.array() - m).square().mean();
  const float sd = var > 1e-12f ? std::sqrt(var) : 1.f;
  if (mean) *mean = m;
  if (stddev) *stddev = sd;
  return (grey.array() - m) / sd;
}

AamModel::AamModel(AamModelData data) : data_(std::move(data)), warp_(makeWarp(data_)) {
  assert(data_.texture.mean.size() == warp_.numPixels() &&
         "AamModel: texture dimension does not match the reference frame");
  assert(data_.appearance.mean.size() == data_.shape.numModes() + data_.texture.numModes() &&
         "AamModel: appearance PCA dimension mismatch");
}

Eigen::VectorXf AamModel::toFramePixels(const Eigen::VectorXf& s) const {
  return framePixels(data_, s);
}

AamProjection AamModel::projectParts(const cv::Mat& image, const Shape68& landmarksPx) const {
  AamProjection out;
  const Eigen::VectorXf shapePx = toShapeVector(landmarksPx);
  const Similarity2D toModel = alignSimilarity(shapePx, data_.shape.mean);
  out.pose = toModel.inverse();
  out.shapeParams = data_.shape.project(toModel.apply(shapePx));
  const cv::Mat grey = image.type() == CV_32FC1 ? image : toGrey32f(image);
  // The reference frame is the normalised frame scaled and shifted, so a pixel of the frame
  // maps to the image through the landmark correspondence alone.
  const Eigen::VectorXf g = warp_.sampleAntiAliased(grey, shapePx);
  out.textureParams = data_.texture.project(normaliseTexture(g));
  out.appearance = appearanceFromParams(out.shapeParams, out.textureParams);
  return out;
}

Eigen::VectorXf AamModel::project(const cv::Mat& image, const Shape68& landmarksPx) const {
  return projectParts(image, landmarksPx).appearance;
}

Eigen::VectorXf AamModel::appearanceFromParams(const Eigen::VectorXf& bs,
                                               const Eigen::VectorXf& bt) const {
  assert(bs.size() == numShapeModes() && bt.size() == numTextureModes());
  Eigen::VectorXf b(bs.size() + bt.size());
  b << data_.shapeWeight * bs, bt;
  return data_.appearance.project(b);
}

void AamModel::paramsFromAppearance(const Eigen::VectorXf& c, Eigen::VectorXf& bs,
                                    Eigen::VectorXf& bt) const {
  assert(c.size() == numAppearanceModes() && "AamModel: appearance vector has wrong size");
  const Eigen::VectorXf b = data_.appearance.reconstruct(c);
  bs = b.head(numShapeModes()) / data_.shapeWeight;
  bt = b.tail(numTextureModes());
}

Eigen::VectorXf AamModel::synthesizeShapeVector(const Eigen::VectorXf& c) const {
  Eigen::VectorXf bs, bt;
  paramsFromAppearance(c, bs, bt);
  return data_.shape.reconstruct(bs);
}

Shape68 AamModel::synthesizeShape(const Eigen::VectorXf& c) const {
  return toShape68(toFramePixels(synthesizeShapeVector(c)));
}

Eigen::VectorXf AamModel::synthesizeTexture(const Eigen::VectorXf& c) const {
  Eigen::VectorXf bs, bt;
  paramsFromAppearance(c, bs, bt);
  return data_.texture.reconstruct(bt);
}

Shape68 AamModel::renderedShape(const Eigen::VectorXf& c, cv::Size size) const {
  assert(size.width > 0 && size.height > 0);
  const float s = std::min(static_cast<float>(size.width) / data_.frameSize.width,
                           static_cast<float>(size.height) / data_.frameSize.height);
  const float ox = 0.5f * (size.width - s * data_.frameSize.width);
  const float oy = 0.5f * (size.height - s * data_.frameSize.height);
  Shape68 out = toShape68(toFramePixels(synthesizeShapeVector(c)));
  for (Eigen::Vector2d& p : out) {
    const cv::Point2f q = toPoint2f(p);
    p = toVector2d({q.x * s + ox, q.y * s + oy});
  }
  return out;
}

cv::Mat AamModel::renderFace(const Eigen::VectorXf& c, cv::Size size) const {
  const Eigen::VectorXf grey = (synthesizeTexture(c).array() * data_.intensityStd +
                                data_.intensityMean).cwiseMax(0.f).cwiseMin(255.f);
  const cv::Mat source = warp_.toImage(grey, 0.f, 2);
  cv::Mat out32 = warpImageToShape(source, warp_.referenceShape(), data_.triangles,
                                   toShapeVector(renderedShape(c, size)), size, -1.f);
  // One extra ring so that re-sampling the face at its own landmarks sees no black border.
  cv::Mat mask;
  cv::threshold(out32, mask, -0.5, 1.0, cv::THRESH_BINARY);
  mask.convertTo(mask, CV_8UC1);
  extendBorder(out32, mask, 1);
  out32.setTo(0.f, mask == 0);
  cv::Mat out;
  out32.convertTo(out, CV_8UC1);
  return out;
}

AamModel buildAam(const std::vector<AamSample>& samples, const AamOptions& options) {
  assert(samples.size() >= 3 && "buildAam: need at least 3 samples");
  const Eigen::Index n = static_cast<Eigen::Index>(samples.size());
  Eigen::MatrixXf shapes(2 * kNumLandmarks, n), texturePoints(2 * kNumLandmarks, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    texturePoints.col(k) = toShapeVector(samples[k].landmarksPx);
    assert((samples[k].shape.size() == 0 || samples[k].shape.size() == 2 * kNumLandmarks) &&
           "buildAam: a sample's shape must have 136 values");
    shapes.col(k) = samples[k].shape.size() ? samples[k].shape : texturePoints.col(k);
  }

  AamModelData d;
  d.numTrainingSamples = static_cast<int>(n);
  const ProcrustesResult gpa = generalisedProcrustes(shapes);
  d.shape = computePca(gpa.aligned, options.shapeVarianceFraction, options.maxModes);

  // Reference frame: the mean shape scaled to the requested width with a 2-pixel margin.
  const Eigen::VectorXf& mean = d.shape.mean;
  float minX = mean(0), maxX = mean(0), minY = mean(1), maxY = mean(1);
  for (int i = 0; i < kNumLandmarks; ++i) {
    minX = std::min(minX, mean(2 * i));
    maxX = std::max(maxX, mean(2 * i));
    minY = std::min(minY, mean(2 * i + 1));
    maxY = std::max(maxY, mean(2 * i + 1));
  }
  constexpr float kMargin = 2.f;
  d.frameScale = static_cast<float>(options.referenceWidthPx) / (maxX - minX);
  d.frameOffset = {kMargin - minX * d.frameScale, kMargin - minY * d.frameScale};
  d.frameSize = {static_cast<int>(std::ceil(options.referenceWidthPx + 2 * kMargin)) + 1,
                 static_cast<int>(std::ceil((maxY - minY) * d.frameScale + 2 * kMargin)) + 1};
  d.triangles = delaunayTriangles(framePixels(d, mean));
  const PiecewiseAffineWarp warp(framePixels(d, mean), d.triangles, d.frameSize);

  Eigen::MatrixXf textures(warp.numPixels(), n);
  double sumMean = 0, sumStd = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    assert(!samples[k].image.empty() && "buildAam: empty image");
    const cv::Mat grey = toGrey32f(samples[k].image);
    float m = 0, sd = 1;
    textures.col(k) = normaliseTexture(warp.sampleAntiAliased(grey, texturePoints.col(k)), &m, &sd);
    sumMean += m;
    sumStd += sd;
  }
  d.intensityMean = static_cast<float>(sumMean / n);
  d.intensityStd = static_cast<float>(sumStd / n);
  d.texture = computePca(textures, options.textureVarianceFraction, options.maxModes);

  const float shapeVar = d.shape.variances.sum();
  const float textureVar = d.texture.variances.sum();
  d.shapeWeight = shapeVar > 0 && textureVar > 0 ? std::sqrt(textureVar / shapeVar) : 1.f;

  const int ks = d.shape.numModes(), kt = d.texture.numModes();
  Eigen::MatrixXf combined(ks + kt, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    combined.col(k).head(ks) = d.shapeWeight * d.shape.project(gpa.aligned.col(k));
    combined.col(k).tail(kt) = d.texture.project(textures.col(k));
  }
  d.appearance = computePca(combined, options.appearanceVarianceFraction, options.maxModes);
  return AamModel(std::move(d));
}

}  // namespace mimic::analysis
