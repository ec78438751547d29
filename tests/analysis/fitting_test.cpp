// The 2.5D AAM's parts against synthetic ground truth (issue 10): pose conventions, the 3D shape
// fit, non-rigid structure from motion, and the fitter on images generated from a known model
// at known pose, shape and texture, fitted back from perturbed starts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "analysis/fitting/aam_fitter.h"
#include "analysis/fitting/face_template_3d.h"
#include "analysis/fitting/nonrigid_sfm.h"
#include "analysis/fitting/one_euro_filter.h"
#include "analysis/fitting/shape_model_3d.h"
#include "synthetic_face_25d.h"

namespace mimic::analysis {
namespace {

using testing::SyntheticFace25D;

float angleDiff(float a, float b) { return std::abs(std::remainder(a - b, 360.f)); }

ShapeModel3D genericRigid() {
  return ShapeModel3D(ShapeModel3DData{normaliseShape3d(genericFaceTemplate3d()),
                                       Eigen::MatrixXf(3 * kNumLandmarks, 0), Eigen::VectorXf(0)});
}

ShapeState stateAt(float yaw, float pitch, float roll, float scale = 50.f) {
  ShapeState s;
  s.rotation = rotationFromAngles(yaw, pitch, roll);
  s.scale = scale;
  s.translation = {200.f, 150.f};
  s.params = Eigen::VectorXf(0);
  return s;
}

TEST(HeadPoseTest, AnglesRoundTrip) {
  for (float yaw : {-40.f, -10.f, 0.f, 25.f})
    for (float pitch : {-30.f, 0.f, 15.f})
      for (float roll : {-20.f, 0.f, 35.f}) {
        float y, p, r;
        anglesFromRotation(rotationFromAngles(yaw, pitch, roll), y, p, r);
        EXPECT_NEAR(y, yaw, 1e-3f);
        EXPECT_NEAR(p, pitch, 1e-3f);
        EXPECT_NEAR(r, roll, 1e-3f);
      }
}

// The sign convention the avatar relies on (renderer frame): yaw > 0 turns the face to the image
// right, pitch > 0 tilts it down, roll > 0 turns it counter-clockwise on screen.
TEST(HeadPoseTest, SignConventionIsTheRenderersOnTheImage) {
  const ShapeModel3D m = genericRigid();
  auto lm = [&](float yaw, float pitch, float roll) { return m.projectLandmarks(stateAt(yaw, pitch, roll)); };
  const Shape68 front = lm(0, 0, 0), yawed = lm(20, 0, 0), pitched = lm(0, 20, 0),
                  rolled = lm(0, 0, 20);
  // Nose tip (30) is in front of the face: it moves with the turn, more than the ears' contour.
  auto pt = [](const Shape68& s, int i) { return toPoint2f(s[i]); };
  EXPECT_GT(pt(yawed, 30).x - pt(front, 30).x, 5.f);
  EXPECT_GT(pt(pitched, 30).y - pt(front, 30).y, 5.f);
  // Counter-clockwise on screen (y down): the image-right eye corner (45) moves up, the left
  // one (36) down.
  EXPECT_LT(pt(rolled, 45).y, pt(front, 45).y - 5.f);
  EXPECT_GT(pt(rolled, 36).y, pt(front, 36).y + 5.f);
}

TEST(HeadPoseTest, GenericEstimateRecoversTheTemplatesPoseWithSigns) {
  const ShapeModel3D m = genericRigid();
  for (float yaw : {-30.f, 0.f, 20.f})
    for (float pitch : {-15.f, 10.f})
      for (float roll : {-12.f, 5.f}) {
        const HeadPose p = estimateHeadPose(m.projectLandmarks(stateAt(yaw, pitch, roll, 60.f)));
        EXPECT_NEAR(p.yawDeg, yaw, 0.05f);
        EXPECT_NEAR(p.pitchDeg, pitch, 0.05f);
        EXPECT_NEAR(p.rollDeg, roll, 0.05f);
        EXPECT_NEAR(p.scale, 60.f, 0.05f);
      }
}

TEST(ShapeModel3DTest, FitRecoversPoseAndDeformationFromExactPoints) {
  const SyntheticFace25D face = SyntheticFace25D::make();
  std::mt19937 rng(5);
  ShapeFitScratch scratch;
  for (int trial = 0; trial < 20; ++trial) {
    const ShapeState truth = face.randomState(rng, 30.f, 20.f);
    Eigen::VectorXf points;
    face.truth.project(truth, points);
    ShapeState s = face.truth.similarityStart(points);
    ShapeFitOptions o;
    o.maxIterations = 50;
    o.noiseFraction = 1e-4f;  // nearly no prior: exact data
    const float rms = face.truth.fit(points, s, scratch, o);
    EXPECT_LT(rms, 0.01f);
    const HeadPose a = s.pose(), b = truth.pose();
    EXPECT_LT(angleDiff(a.yawDeg, b.yawDeg), 0.1f);
    EXPECT_LT(angleDiff(a.pitchDeg, b.pitchDeg), 0.1f);
    EXPECT_LT(angleDiff(a.rollDeg, b.rollDeg), 0.1f);
    EXPECT_LT((s.params - truth.params).cwiseAbs().maxCoeff(), 0.005f);
  }
}

// Non-rigid SfM on the synthetic person's landmarks (0.3 px noise, head turns up to 25 / 15
// degrees): the recovered model reprojects to the noise level, its poses match the truth, and
// its depth is the person's, not the template's (the truth's depth is 1.3x the template's,
// perturbed per point).
TEST(NonRigidSfmTest, RecoversDepthPosesAndDeformationOfAKnownPerson) {
  const SyntheticFace25D face = SyntheticFace25D::make();
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 0.3f);
  std::vector<Eigen::VectorXf> tracks;
  std::vector<ShapeState> truths;
  for (int f = 0; f < 300; ++f) {
    const ShapeState t = face.randomState(rng, 25.f, 15.f);
    Eigen::VectorXf p;
    face.truth.project(t, p);
    for (Eigen::Index i = 0; i < p.size(); ++i) p(i) += noise(rng);
    tracks.push_back(p);
    truths.push_back(t);
  }
  auto result = buildShapeModel3D(tracks, genericFaceTemplate3d());
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_LT(result->rmsPx, 0.45f);  // 0.3 px of noise per coordinate: ~0.42 px per point
  EXPECT_GE(result->model.modes.cols(), 3);
  EXPECT_LE(result->model.modes.cols(), 12);
  float yawErr = 0, pitchErr = 0;
  for (size_t i = 0; i < result->frames.size(); ++i) {
    const HeadPose a = result->states[i].pose(), b = truths[result->frames[i]].pose();
    yawErr = std::max(yawErr, angleDiff(a.yawDeg, b.yawDeg));
    pitchErr = std::max(pitchErr, angleDiff(a.pitchDeg, b.pitchDeg));
  }
  EXPECT_LT(yawErr, 3.f);
  EXPECT_LT(pitchErr, 3.f);
  // Depth: the recovered mean against the truth and against the template (both normalised and
  // aligned by the same gauge, the template's orientation).
  const Eigen::VectorXf truthMean = face.truth.data().mean;
  const Eigen::VectorXf templ = normaliseShape3d(genericFaceTemplate3d());
  const Eigen::VectorXf got = result->model.mean;
  double errTruth = 0, errTemplate = 0;
  for (int j = 0; j < kNumLandmarks; ++j) {
    errTruth += std::pow(got(3 * j + 2) - truthMean(3 * j + 2), 2);
    errTemplate += std::pow(templ(3 * j + 2) - truthMean(3 * j + 2), 2);
  }
  EXPECT_LT(errTruth, 0.25 * errTemplate) << "recovered depth RMS " << std::sqrt(errTruth / 68)
                                          << ", template's " << std::sqrt(errTemplate / 68);
}

TEST(NonRigidSfmTest, TooFewFramesIsAnError) {
  std::vector<Eigen::VectorXf> tracks(5, Eigen::VectorXf::Zero(136));
  auto r = buildShapeModel3D(tracks, genericFaceTemplate3d());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "need at least 10 frames of landmarks for the 3D shape model, got 5");
}

// The synthetic person's AAM: textures sampled under the projected 3D shapes, shapes frontal.
struct SyntheticAam {
  SyntheticFace25D face = SyntheticFace25D::make();
  Triangles triangles = face.triangles();
  AamModel aam = build();

  AamModel build() {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    std::vector<AamSample> samples;
    for (int i = 0; i < 60; ++i) {
      const ShapeState s = face.randomState(rng, 20.f, 15.f);
      AamSample a;
      a.image = face.render(s, u(rng), triangles);
      a.landmarksPx = face.truth.projectLandmarks(s);
      a.shape = face.truth.frontal(s.params);
      samples.push_back(std::move(a));
    }
    AamOptions o;
    o.referenceWidthPx = 64;
    return buildAam(samples, o);
  }
};

const SyntheticAam& syntheticAam() {
  static const SyntheticAam s;
  return s;
}

ShapeState perturb(const ShapeState& s, std::mt19937& rng, float deg, float px, float scaleFrac) {
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  ShapeState out = s;
  const HeadPose p = s.pose();
  out.rotation = rotationFromAngles(p.yawDeg + deg * u(rng), p.pitchDeg + deg * u(rng),
                                    p.rollDeg + 0.5f * deg * u(rng));
  out.translation += Eigen::Vector2f(px * u(rng), px * u(rng));
  out.scale *= 1.f + scaleFrac * u(rng);
  out.params.setZero();
  return out;
}

float rmsPx(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return std::sqrt((a - b).squaredNorm() / kNumLandmarks);
}

// Images generated from the model at known pose (yaw/pitch up to +-25 degrees), shape and
// texture, fitted back from perturbed starts (6 degrees, 6 px, 6 % scale, neutral shape).
TEST(AamFitterTest, RecoversPoseShapeAndTextureOfGeneratedImages) {
  const SyntheticAam& s = syntheticAam();
  const AamFitter fitter(s.aam.data(), s.face.truth);
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  AamFitScratch scratch;
  AamFitResult result;
  std::vector<float> errors;
  float worstYaw = 0, worstPitch = 0, worstRoll = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const ShapeState truth = s.face.randomState(rng, 25.f, 25.f);
    const cv::Mat image = s.face.render(truth, u(rng), s.triangles);
    fitter.fit(image, perturb(truth, rng, 6.f, 6.f, 0.06f), scratch, result);
    Eigen::VectorXf expected;
    s.face.truth.project(truth, expected);
    errors.push_back(rmsPx(result.landmarksPx, expected));
    const HeadPose a = result.state.pose(), b = truth.pose();
    worstYaw = std::max(worstYaw, angleDiff(a.yawDeg, b.yawDeg));
    worstPitch = std::max(worstPitch, angleDiff(a.pitchDeg, b.pitchDeg));
    worstRoll = std::max(worstRoll, angleDiff(a.rollDeg, b.rollDeg));
    // The fit explains the image at least as well as the truth does (large turns hide part of
    // the face, so neither residual is zero).
    EXPECT_LT(result.residual, 1.1f * fitter.residualAt(image, truth, scratch) + 0.02f)
        << "trial " << trial;
  }
  std::sort(errors.begin(), errors.end());
  // Faces are ~150 px wide: 1 px is under 1 % of the face.
  EXPECT_LT(errors[errors.size() / 2], 0.5f);
  EXPECT_LT(errors.back(), 1.5f);
  EXPECT_LT(worstYaw, 2.5f);
  EXPECT_LT(worstPitch, 2.5f);
  EXPECT_LT(worstRoll, 1.0f);
}

// The costs the result keeps fall from the first iteration to the last (convergence can be
// inspected), and a converged fit is a fixed point: fitting again from it moves nothing.
TEST(AamFitterTest, CostsDecreaseAndAConvergedFitIsAFixedPoint) {
  const SyntheticAam& s = syntheticAam();
  const AamFitter fitter(s.aam.data(), s.face.truth);
  std::mt19937 rng(4);
  const ShapeState truth = s.face.randomState(rng, 15.f, 15.f);
  const cv::Mat image = s.face.render(truth, 0.3f, s.triangles);
  AamFitScratch scratch;
  AamFitResult first, second;
  fitter.fit(image, perturb(truth, rng, 5.f, 5.f, 0.05f), scratch, first);
  ASSERT_GE(first.numCosts, 2);
  EXPECT_LT(first.costs[first.numCosts - 1], 0.5f * first.costs[0]);
  EXPECT_TRUE(first.converged);
  fitter.fit(image, first.state, scratch, second);
  EXPECT_LT(rmsPx(first.landmarksPx, second.landmarksPx), 0.1f);
  // Each level stops at once: its first step is below the tolerance (or two at most, as the
  // coarse level's optimum differs from the fine one's by a fraction of a pixel).
  EXPECT_LE(second.iterations, 2 * fitter.options().levels + 2);
}

// The residual tells a face from something else: on the background alone, or on the face with
// its mouth covered, it is far above the residual of a good fit.
TEST(AamFitterTest, ResidualSeparatesTheFaceFromNonFaces) {
  const SyntheticAam& s = syntheticAam();
  const AamFitter fitter(s.aam.data(), s.face.truth);
  std::mt19937 rng(9);
  const ShapeState truth = s.face.randomState(rng, 10.f, 10.f);
  const cv::Mat image = s.face.render(truth, 0.f, s.triangles);
  AamFitScratch scratch;
  const float good = fitter.residualAt(image, truth, scratch);
  cv::Mat empty;
  s.face.background.convertTo(empty, CV_8UC1);
  cv::cvtColor(empty, empty, cv::COLOR_GRAY2BGR);
  const float none = fitter.residualAt(empty, truth, scratch);
  cv::Mat covered = image.clone();
  const Shape68 lm = s.face.truth.projectLandmarks(truth);
  cv::rectangle(covered, cv::Point(cvRound(toPoint2f(lm[48]).x) - 12, cvRound(toPoint2f(lm[33]).y)),
                cv::Point(cvRound(toPoint2f(lm[54]).x) + 12, cvRound(toPoint2f(lm[8]).y)),
                cv::Scalar(230, 230, 230), -1);
  const float hand = fitter.residualAt(covered, truth, scratch);
  EXPECT_LT(good, 0.15f);
  EXPECT_GT(none, 4 * good);
  EXPECT_GT(hand, 2 * good);
}

// A start far off (15 % of the face radius, 12 degrees) converges with the coarse level and
// more often than with the fine level alone.
TEST(AamFitterTest, CoarseLevelWidensTheBasinOfConvergence) {
  const SyntheticAam& s = syntheticAam();
  AamFitterOptions one;
  one.levels = 1;
  const AamFitter fine(s.aam.data(), s.face.truth, one), pyramid(s.aam.data(), s.face.truth);
  std::mt19937 rng(31);
  AamFitScratch scratch;
  AamFitResult r;
  int fineOk = 0, pyramidOk = 0;
  constexpr int kTrials = 25;
  for (int trial = 0; trial < kTrials; ++trial) {
    const ShapeState truth = s.face.randomState(rng, 15.f, 15.f);
    const cv::Mat image = s.face.render(truth, 0.f, s.triangles);
    const ShapeState start = perturb(truth, rng, 12.f, 0.15f * truth.scale, 0.1f);
    Eigen::VectorXf expected;
    s.face.truth.project(truth, expected);
    fine.fit(image, start, scratch, r);
    fineOk += rmsPx(r.landmarksPx, expected) < 1.5f;
    pyramid.fit(image, start, scratch, r);
    pyramidOk += rmsPx(r.landmarksPx, expected) < 1.5f;
  }
  EXPECT_GE(pyramidOk, kTrials * 8 / 10);
  EXPECT_GE(pyramidOk, fineOk);
}

TEST(AamFitterTest, PyramidStepIsOpenCvsPyrDown) {
  // The fitter's allocation-free pyramid step against cv::pyrDown, odd and even sizes.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 255.f);
  for (const cv::Size size : {cv::Size(37, 23), cv::Size(64, 48), cv::Size(5, 6)}) {
    cv::Mat src(size, CV_32F);
    for (int y = 0; y < src.rows; ++y)
      for (int x = 0; x < src.cols; ++x) src.at<float>(y, x) = u(rng);
    cv::Mat expected, rows, actual;
    cv::pyrDown(src, expected);
    pyrDownInto(src, rows, actual);
    ASSERT_EQ(actual.size(), expected.size());
    EXPECT_LT(cv::norm(actual, expected, cv::NORM_INF), 1e-3) << size;
  }
}

TEST(OneEuroFilterTest, SmoothsAStillSignalAndFollowsARamp) {
  OneEuroFilter f(1, {1.0f, 0.05f, 1.0f});
  std::mt19937 rng(2);
  std::normal_distribution<float> noise(0.f, 1.f);
  // Still: the output's variance is a fraction of the input's.
  double inVar = 0, outVar = 0;
  for (int i = 0; i < 500; ++i) {
    float v = noise(rng);
    inVar += v * v;
    f.apply(&v, 1.0 / 30);
    if (i > 30) outVar += v * v;
  }
  EXPECT_LT(outVar, 0.2 * inVar);
  // A fast ramp (300 units/s): the speed raises the cut-off, the lag stays small.
  f.reset();
  float v = 0;
  for (int i = 0; i < 60; ++i) {
    v = 10.f * i;
    f.apply(&v, 1.0 / 30);
  }
  EXPECT_GT(v, 10.f * 59 - 25.f);
}

}  // namespace
}  // namespace mimic::analysis
