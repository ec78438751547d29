#include "analysis/manifold/expression_labels.h"

#include <array>
#include <cmath>

namespace mimic::analysis {

namespace {

constexpr int kRigid[] = {27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 39, 42, 45};

// The measures are taken in float, on the points as the analysis measured them.
using Points = std::array<cv::Point2f, kNumLandmarks>;

Points toPoints(const Shape68& shape) {
  Points p;
  for (int i = 0; i < kNumLandmarks; ++i) p[i] = toPoint2f(shape[i]);
  return p;
}

cv::Point2f mean(const Points& p, std::initializer_list<int> idx) {
  cv::Point2f s(0, 0);
  for (int i : idx) s += p[i];
  return s * (1.f / static_cast<float>(idx.size()));
}

struct Measures {
  float cornerHeight, mouthOpen, mouthWidth, upperLipHeight, browHeight, innerBrowHeight,
      browGap, eyeOpen;
};

Measures measure(const Points& p) {
  const float eyeY = 0.5f * (mean(p, {36, 37, 38, 39, 40, 41}).y + mean(p, {42, 43, 44, 45, 46, 47}).y);
  Measures m;
  m.cornerHeight = p[33].y - 0.5f * (p[48].y + p[54].y);  // up is positive
  m.mouthOpen = p[66].y - p[62].y;
  m.mouthWidth = std::hypot(p[54].x - p[48].x, p[54].y - p[48].y);
  m.upperLipHeight = p[33].y - p[51].y;
  float brow = 0;
  for (int i = 17; i <= 26; ++i) brow += p[i].y;
  m.browHeight = eyeY - brow / 10.f;
  m.innerBrowHeight = eyeY - 0.5f * (p[21].y + p[22].y);
  m.browGap = std::hypot(p[22].x - p[21].x, p[22].y - p[21].y);
  m.eyeOpen = 0.25f * ((p[41].y - p[37].y) + (p[40].y - p[38].y) + (p[47].y - p[43].y) +
                       (p[46].y - p[44].y));
  return m;
}

}  // namespace

ExpressionFeatures expressionFeatures(const Shape68& neutralShape, const Shape68& expressionShape) {
  const Points neutral = toPoints(neutralShape), expression = toPoints(expressionShape);
  // Align the expression onto the neutral on rigid points only, so that a jaw drop or a brow
  // raise is not absorbed by the similarity.
  Eigen::VectorXf from(2 * std::size(kRigid)), to(2 * std::size(kRigid));
  for (size_t k = 0; k < std::size(kRigid); ++k) {
    from(2 * k) = expression[kRigid[k]].x;
    from(2 * k + 1) = expression[kRigid[k]].y;
    to(2 * k) = neutral[kRigid[k]].x;
    to(2 * k + 1) = neutral[kRigid[k]].y;
  }
  const Points e = toPoints(toShape68(alignSimilarity(from, to).apply(toShapeVector(expressionShape))));
  const float iod = std::hypot(mean(neutral, {42, 43, 44, 45, 46, 47}).x - mean(neutral, {36, 37, 38, 39, 40, 41}).x,
                               mean(neutral, {42, 43, 44, 45, 46, 47}).y - mean(neutral, {36, 37, 38, 39, 40, 41}).y);
  const Measures a = measure(neutral), b = measure(e);
  const float s = iod > 0 ? 1.f / iod : 0.f;
  ExpressionFeatures f;
  f.cornerLift = (b.cornerHeight - a.cornerHeight) * s;
  f.mouthOpen = (b.mouthOpen - a.mouthOpen) * s;
  f.mouthWidth = (b.mouthWidth - a.mouthWidth) * s;
  f.upperLipRaise = (b.upperLipHeight - a.upperLipHeight) * s;
  f.browRaise = (b.browHeight - a.browHeight) * s;
  f.innerBrowRaise = (b.innerBrowHeight - a.innerBrowHeight) * s;
  f.browGap = (b.browGap - a.browGap) * s;
  f.eyeOpen = (b.eyeOpen - a.eyeOpen) * s;
  return f;
}

ExpressionLabel suggestLabel(const Shape68& neutral, const Shape68& expression, float t) {
  ExpressionLabel out;
  const ExpressionFeatures f = expressionFeatures(neutral, expression);
  out.features = f;
  if (f.browRaise > t && f.mouthOpen > 2 * t && f.eyeOpen > -t / 2 && f.mouthWidth < 2 * t)
    out.label = "surprise";
  else if (f.innerBrowRaise > t && f.eyeOpen > t / 2 && f.mouthWidth > t)
    out.label = "fear";
  else if (f.cornerLift > t && f.mouthWidth > t)
    out.label = "joy";
  else if (f.upperLipRaise > t && f.cornerLift <= t / 2 && f.browRaise < t / 2)
    out.label = "disgust";
  else if (f.browRaise < -t / 2 && f.browGap < -t / 2)
    out.label = "anger";
  else if (f.cornerLift < -t / 2 && f.innerBrowRaise > t / 2 && f.mouthWidth < t)
    out.label = "sadness";
  else
    out.label = "unlabelled";
  return out;
}

std::vector<ExpressionLabel> labelDirections(const AamModel& aam, const DominantDirections& dirs,
                                             float threshold) {
  const Shape68 neutral = aam.synthesizeShape(dirs.neutral);
  std::vector<ExpressionLabel> out;
  for (int i = 0; i < dirs.numDirections(); ++i)
    out.push_back(suggestLabel(neutral, aam.synthesizeShape(dirs.neutral + dirs.directions.col(i)),
                               threshold));
  return out;
}

}  // namespace mimic::analysis
