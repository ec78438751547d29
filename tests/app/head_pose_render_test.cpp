// The 2.5D AAM's head pose against renders of the default head at known poses (issue 10): a
// person model is calibrated on a rendered sequence (varied expressions and head poses, the
// landmarks known exactly from the avatar's landmark vertices), then renders at known yaw,
// pitch and roll are fitted by the AAM fitter from a perturbed start. Of the fits the person's
// quality gate accepts (as the tracker does), four in five must be within 3 degrees of the
// rendered pose (measured: nine in ten; all within 6), every one within 2.5 px of the landmarks; the gate may reject
// at most one fit in ten, and only real failures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "analysis/fitting/aam_fitter.h"
#include "analysis/person_model/calibration.h"
#include "avatar/model/default_head.h"
#include "../render/render_test_support.h"
#include "avatar_landmarks.h"

namespace mimic::app {
namespace {


class RenderedHeadPoseTest : public render::testing::GlTest {
 protected:
  void SetUp() override {
    GlTest::SetUp();
    if (HasFatalFailure()) return;
    model_ = std::make_unique<avatar::AvatarModel>(avatar::toAvatarModel(avatar::buildDefaultHead()));
    auto renderer = render::AvatarRenderer::create(*model_, {400, 400});
    ASSERT_TRUE(renderer) << renderer.error().message;
    renderer_ = std::move(*renderer);
  }
  void TearDown() override {
    renderer_.reset();
    GlTest::TearDown();
  }

  std::vector<float> randomWeights(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<float> w(model_->channels.size(), 0.f);
    for (const char* name : {"jawOpen", "mouthSmileLeft", "mouthSmileRight", "browInnerUp",
                             "mouthFunnel", "eyeBlinkLeft", "eyeBlinkRight", "browDownLeft"})
      if (u(rng) < 0.35f) w[*model_->findChannel(name)] = 0.8f * u(rng);
    return w;
  }

  std::unique_ptr<avatar::AvatarModel> model_;
  std::unique_ptr<render::AvatarRenderer> renderer_;
};

TEST_F(RenderedHeadPoseTest, FourInFiveFittedPosesAreWithinThreeDegrees) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<analysis::CalibrationSample> samples;
  for (int i = 0; i < 160; ++i) {
    const std::vector<float> w = randomWeights(rng);
    // Poses a little beyond the tested ones (yaw 20, pitch 10, roll 8): the AAM is fitted within
    // the range it was calibrated on, as a person calibrates facing the camera.
    const render::HeadRotation head{24.f * u(rng), 14.f * u(rng), 10.f * u(rng)};
    analysis::CalibrationSample s;
    s.seq = i;
    s.image = renderer_->render(w, head);
    s.landmarksPx = mimic::testing::projectedLandmarks(*model_, *renderer_, w);
    samples.push_back(std::move(s));
  }
  analysis::CalibrationOptions options;
  options.progress = false;
  options.maxYawDeg = options.maxPitchDeg = 90;  // keep every rendered pose
  auto person = analysis::buildPersonModel(samples, "rendered default head", options);
  ASSERT_TRUE(person) << person.error().message;
  ASSERT_TRUE(person->hasShapeModel());
  const analysis::ShapeModel3D shape(person->shape3d);
  const analysis::AamFitter fitter(person->aam, shape);

  analysis::AamFitScratch scratch;
  analysis::AamFitResult result;
  analysis::ShapeFitScratch shapeScratch;
  float worst = 0, worstPx = 0;
  int fits = 0, rejected = 0;
  std::vector<float> errors;
  for (float yaw : {-20.f, -10.f, 0.f, 12.f, 20.f})
    for (float pitch : {-10.f, 0.f, 10.f})
      for (float roll : {-8.f, 5.f}) {
        const std::vector<float> w = randomWeights(rng);
        const render::HeadRotation head{yaw, pitch, roll};
        const cv::Mat image = renderer_->render(w, head);
        const analysis::Shape68 truth = mimic::testing::projectedLandmarks(*model_, *renderer_, w);
        // Start: the 3D model fitted to the true points, then moved (4 px, 5 degrees) with half
        // its deformation (a large change of expression from one frame to the next).
        const Eigen::VectorXf points = analysis::toShapeVector(truth);
        analysis::ShapeState start = shape.similarityStart(points);
        shape.fit(points, start, shapeScratch);
        const analysis::HeadPose p0 = start.pose();
        start.rotation = analysis::rotationFromAngles(p0.yawDeg + 5.f * u(rng),
                                                      p0.pitchDeg + 5.f * u(rng), p0.rollDeg);
        start.translation += Eigen::Vector2f(4.f * u(rng), 4.f * u(rng));
        start.params *= 0.5f;
        fitter.fit(image, start, scratch, result);
        const analysis::HeadPose got = result.state.pose();
        const float px = std::sqrt((result.landmarksPx - points).squaredNorm() / 68);
        SCOPED_TRACE(::testing::Message() << "rendered yaw " << yaw << " pitch " << pitch << " roll "
                                          << roll << ", fitted " << got.yawDeg << " "
                                          << got.pitchDeg << " " << got.rollDeg << ", " << px
                                          << " px, residual " << result.residual);
        ++fits;
        if (!(result.residual <= person->fitGate)) {
          // The tracker's quality gate flags this fit (it re-initialises from dlib): it must be
          // a real failure, not a good fit the gate wrongly rejects.
          ++rejected;
          EXPECT_GT(px, 2.5f);
          continue;
        }
        const float error = std::max({std::abs(got.yawDeg - yaw), std::abs(got.pitchDeg - pitch),
                                      std::abs(got.rollDeg - roll)});
        errors.push_back(error);
        EXPECT_LT(error, 6.f);
        EXPECT_LT(px, 2.5f);
        worst = std::max(worst, error);
        worstPx = std::max(worstPx, px);
      }
  const auto within3 = std::count_if(errors.begin(), errors.end(), [](float e) { return e <= 3.f; });
  std::printf("%d of %d fits past the gate %.3f, %d within 3 degrees; worst angle error %.2f "
              "degrees, worst landmark RMS %.2f px\n",
              fits - rejected, fits, person->fitGate, static_cast<int>(within3), worst, worstPx);
  EXPECT_LE(rejected, fits / 10) << "the fitter fails from these starts too often";
  // Measured: 27 of 30 within 3 degrees; the others have the landmarks right (about 1 px) with
  // the pitch 4-5 degrees off: under weak perspective a deformation mode can stand in for a
  // little pitch. The bar, four in five (24 of 30), leaves three fits of margin: the starts are
  // seeded, so the count moves only when the fitter or the renders change, and a fitter that
  // loses four more poses than today fails here.
  EXPECT_GE(within3 * 5, static_cast<long>(errors.size()) * 4) << within3 << " of " << errors.size();
  std::sort(errors.begin(), errors.end());
  ASSERT_FALSE(errors.empty());
  EXPECT_LT(errors[errors.size() / 2], 1.5f) << "median worst-angle error";
}

}  // namespace
}  // namespace mimic::app
