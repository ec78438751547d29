// Suggested emotion labels from landmark geometry (issue 3, item 7).
#include "analysis/manifold/expression_labels.h"

#include <gtest/gtest.h>

#include "analysis/aam/synthetic_face.h"

namespace mimic::analysis {
namespace {

// Deformations of the synthetic face (units: the face is ~40 units between eye centres).
Shape68 moved(Shape68 p, std::initializer_list<int> idx, float dx, float dy) {
  for (int i : idx) p[i] = toVector2d(toPoint2f(p[i]) + cv::Point2f(dx, dy));
  return p;
}

Shape68 joy(const Shape68& n) {
  Shape68 p = moved(n, {48}, -3.f, -3.f);
  p = moved(p, {54}, 3.f, -3.f);
  p = moved(p, {41, 40, 47, 46}, 0.f, -1.f);  // cheeks push the lower lids up
  return p;
}
Shape68 surprise(const Shape68& n) {
  Shape68 p = moved(n, {17, 18, 19, 20, 21, 22, 23, 24, 25, 26}, 0.f, -5.f);
  return moved(p, {56, 57, 58, 65, 66, 67, 5, 6, 7, 8, 9, 10, 11}, 0.f, 8.f);
}
Shape68 anger(const Shape68& n) {
  Shape68 p = moved(n, {17, 18, 19, 20, 21}, 1.5f, 3.f);
  return moved(p, {22, 23, 24, 25, 26}, -1.5f, 3.f);
}
Shape68 sadness(const Shape68& n) {
  Shape68 p = moved(n, {48, 54}, 0.f, 3.f);
  return moved(p, {21, 22}, 0.f, -3.f);
}

TEST(ExpressionLabels, RecognisesPlantedDeformations) {
  const Shape68 n = syntheticFrontalFace();
  EXPECT_EQ(suggestLabel(n, joy(n)).label, "joy");
  EXPECT_EQ(suggestLabel(n, surprise(n)).label, "surprise");
  EXPECT_EQ(suggestLabel(n, anger(n)).label, "anger");
  EXPECT_EQ(suggestLabel(n, sadness(n)).label, "sadness");
  EXPECT_EQ(suggestLabel(n, n).label, "unlabelled");
  // A sideways shift of the jaw alone means nothing we know.
  EXPECT_EQ(suggestLabel(n, moved(n, {6, 7, 8, 9, 10}, 3.f, 0.f)).label, "unlabelled");
}

TEST(ExpressionLabels, ALaughIsJoyAndCryingIsNot) {
  const Shape68 n = syntheticFrontalFace();
  // A laugh (franck.webm): wide smile, jaw dropped, brows up a little, eyes squeezed. It has
  // what the surprise rule looks at (brows up, mouth open) but squeezed eyes and a stretched
  // mouth.
  Shape68 laugh = moved(n, {48}, -6.f, -2.f);
  laugh = moved(laugh, {54}, 6.f, -2.f);
  laugh = moved(laugh, {17, 18, 19, 20, 21, 22, 23, 24, 25, 26}, 0.f, -2.5f);
  laugh = moved(laugh, {56, 57, 58, 65, 66, 67, 5, 6, 7, 8, 9, 10, 11}, 0.f, 6.f);
  laugh = moved(laugh, {41, 40, 47, 46}, 0.f, -2.f);
  EXPECT_EQ(suggestLabel(n, laugh).label, "joy");
  // Crying (the Pexels clip): eyes squeezed and corners pulled up, but the mouth narrows.
  Shape68 crying = moved(n, {48}, 3.f, -3.f);
  crying = moved(crying, {54}, -3.f, -3.f);
  crying = moved(crying, {41, 40, 47, 46}, 0.f, -2.f);
  EXPECT_NE(suggestLabel(n, crying).label, "joy");
  // Looking down with closed eyes (franck.webm): the corners seem to rise towards the nose but
  // the mouth does not widen.
  Shape68 down = moved(n, {48, 54}, 0.f, -3.f);
  down = moved(down, {37, 38, 43, 44}, 0.f, 2.f);
  EXPECT_EQ(suggestLabel(n, down).label, "unlabelled");
  // A wide smile whose corners sit a little lower: not sadness.
  Shape68 wide = moved(n, {48}, -5.f, 2.f);
  wide = moved(wide, {54}, 5.f, 2.f);
  wide = moved(wide, {21, 22}, 0.f, -3.f);
  EXPECT_NE(suggestLabel(n, wide).label, "sadness");
}

TEST(ExpressionLabels, IgnoresHeadSimilarityAndMeasuresInInterocularUnits) {
  const Shape68 n = syntheticFrontalFace();
  const Shape68 s = surprise(n);
  // The same expression, 1.7x larger, rotated and shifted, must read the same.
  Similarity2D t;
  t.a = 1.7f * std::cos(0.3f);
  t.b = 1.7f * std::sin(0.3f);
  t.tx = 40.f;
  t.ty = -12.f;
  const Shape68 moved = toShape68(t.apply(toShapeVector(s)));
  const ExpressionFeatures a = expressionFeatures(n, s), b = expressionFeatures(n, moved);
  EXPECT_NEAR(a.browRaise, b.browRaise, 1e-4f);
  EXPECT_NEAR(a.mouthOpen, b.mouthOpen, 1e-4f);
  EXPECT_NEAR(a.browRaise, 5.f / 40.f, 1e-3f);  // 5 units over an IOD of 40
  EXPECT_EQ(suggestLabel(n, moved).label, "surprise");
}

}  // namespace
}  // namespace mimic::analysis
