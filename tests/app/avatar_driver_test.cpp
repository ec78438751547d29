// AvatarDriver (and its LandmarkRetargeter) against ground truth made with the avatar itself: the
// default head is rendered at known morph weights and head rotations, its 68 landmark vertices
// are projected with the renderer's camera, and those 2D points are fed in as a tracked face.
// What comes back must be the weights and rotation that made them (on the right side: a
// mirrored mapping would put a left smile on the right). The retargeter's solve alone, which
// needs no GL, is tested in tests/avatar/landmark_retarget_test.cpp.
#include <gtest/gtest.h>

#include "analysis/fitting/face_template_3d.h"

#include <cmath>

#include "avatar/drive/avatar_driver.h"
#include "avatar/model/default_head.h"
#include "avatar/motion/dynamics_params.h"
#include "../render/render_test_support.h"
#include "avatar_landmarks.h"

namespace mimic::app {
namespace {

class AvatarDriverTest : public render::testing::GlTest {
 protected:
  static void SetUpTestSuite() {
    model_ = new avatar::AvatarModel(avatar::toAvatarModel(avatar::buildDefaultHead()));
  }
  static void TearDownTestSuite() { delete model_; }

  void SetUp() override {
    GlTest::SetUp();
    if (HasFatalFailure()) return;
    auto renderer = render::AvatarRenderer::create(*model_, {640, 720});
    ASSERT_TRUE(renderer) << renderer.error().message;
    renderer_ = std::move(*renderer);
    auto dynamics = avatar::loadDynamics(std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json");
    ASSERT_TRUE(dynamics) << dynamics.error().message;
    dynamics_ = *dynamics;
  }
  void TearDown() override {
    renderer_.reset();
    GlTest::TearDown();
  }

  // The avatar's landmarks as the tracker would report them for a render at `weights`, `head`.
  analysis::FaceFit landmarksOf(const std::vector<float>& weights, render::HeadRotation head) {
    renderer_->render(weights, head);  // sets the camera and head used by project()
    analysis::FaceFit face;
    face.status = analysis::FitStatus::kOk;
    face.landmarksPx = mimic::testing::projectedLandmarks(*model_, *renderer_, weights);
    // The pose as the tracker reports it without a person model: the generic template (the
    // default head's own landmarks) fitted to the points.
    face.headPose = analysis::estimateHeadPose(face.landmarksPx);
    return face;
  }

  std::vector<float> weightsWith(std::initializer_list<std::pair<const char*, float>> set) {
    std::vector<float> w(model_->channels.size(), 0.0f);
    for (const auto& [name, value] : set) w[*model_->findChannel(name)] = value;
    return w;
  }

  float weight(const avatar::AvatarDriver& d, const char* name) {
    return d.weights()[*model_->findChannel(name)];
  }

  static avatar::AvatarModel* model_;
  std::unique_ptr<render::AvatarRenderer> renderer_;
  avatar::DynamicsParams dynamics_;
};
avatar::AvatarModel* AvatarDriverTest::model_ = nullptr;

TEST_F(AvatarDriverTest, FollowsARenderedExpressionOnTheRightSide) {
  auto driver = avatar::AvatarDriver::create(*model_, dynamics_, 7);
  ASSERT_TRUE(driver) << driver.error().message;
  driver->setNoise(false);
  const analysis::FaceFit neutral = landmarksOf(weightsWith({}), {});
  driver->setPersonNeutral(neutral.landmarksPx);
  const analysis::FaceFit smile =
      landmarksOf(weightsWith({{"mouthSmileLeft", 0.8f}, {"jawOpen", 0.35f}}), {});
  for (int i = 0; i < 50; ++i) {  // 2 s at 25 fps: the motion models settle
    driver->observe(smile);
    driver->step(0.04);
  }
  EXPECT_GT(weight(*driver, "mouthSmileLeft"), 0.4);
  EXPECT_GT(weight(*driver, "mouthSmileLeft"), 2 * weight(*driver, "mouthSmileRight"));
  EXPECT_NEAR(weight(*driver, "jawOpen"), 0.35, 0.15);
  EXPECT_LT(weight(*driver, "eyeBlinkLeft"), 0.2);
  EXPECT_LT(weight(*driver, "browInnerUp"), 0.2);
  // Lost face: after the hold and the relaxation the avatar is back near neutral.
  for (int i = 0; i < 100; ++i) {
    driver->observeLost();
    driver->step(0.04);
  }
  EXPECT_LT(weight(*driver, "mouthSmileLeft"), 0.1);
  EXPECT_LT(weight(*driver, "jawOpen"), 0.1);
}

TEST_F(AvatarDriverTest, HeadRotationHasTheSignsAndRoughSizeOfTheRenderedOne) {
  // Degrees (AvatarPose's unit): 0.3, 0.2 and 0.25 rad.
  for (const render::HeadRotation truth : {render::HeadRotation{17.19f, 0, 0},
                                           render::HeadRotation{-17.19f, 0, 0},
                                           render::HeadRotation{0, 11.46f, 0},
                                           render::HeadRotation{0, 0, 14.32f}}) {
    auto driver = avatar::AvatarDriver::create(*model_, dynamics_, 7);
    ASSERT_TRUE(driver);
    const analysis::FaceFit front = landmarksOf(weightsWith({}), {});
    driver->observe(front);  // the rest pose the rotation is measured from
    driver->step(0.04);
    const analysis::FaceFit turned = landmarksOf(weightsWith({}), truth);
    for (int i = 0; i < 25; ++i) {
      driver->observe(turned);
      driver->step(0.04);
    }
    const render::HeadRotation got = driver->head();
    SCOPED_TRACE(::testing::Message() << "truth " << truth.yawDeg << " " << truth.pitchDeg << " "
                                    << truth.rollDeg << " got " << got.yawDeg << " "
                                    << got.pitchDeg << " " << got.rollDeg);
    // Weak-perspective fit of the avatar's own landmark template to a perspective render:
    // signs exact, sizes within 20 % (the perspective of the render camera is not modelled).
    auto check = [](float t, float g) {
      if (t == 0) return std::abs(g) < 2.865f;  // 0.05 rad
      return g * t > 0 && std::abs(g) > 0.8f * std::abs(t) && std::abs(g) < 1.2f * std::abs(t);
    };
    EXPECT_TRUE(check(truth.yawDeg, got.yawDeg));
    EXPECT_TRUE(check(truth.pitchDeg, got.pitchDeg));
    EXPECT_TRUE(check(truth.rollDeg, got.rollDeg));
  }
}

}  // namespace
}  // namespace mimic::app
