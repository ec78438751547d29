// GL tests of the avatar renderer: golden images of the default head, GPU morph blending
// against a CPU-blended reference, the RPM avatar's jawOpen, and the other shared avatars.
// They need an OpenGL 3.3 context, which EGL provides without a display (label "gl").
#include <algorithm>
#include <limits>

#include "avatar/model/gltf_loader.h"
#include "render/gl/avatar_renderer.h"
#include "render_test_support.h"

namespace mimic::render {
namespace {

using testing::GlTest;

// Golden thresholds. On one machine llvmpipe is deterministic (differences are exactly 0). The
// slack is for other Mesa/LLVM builds and CPUs (different SIMD width), which round
// rasterisation and MSAA coverage differently at silhouettes and seams: a few edge pixels may
// differ strongly (hence a generous max), but the image as a whole barely (mean). For scale: the
// smallest real change tested here, one eye blinking, moves the mean by ~0.15 and the max to
// ~190 at this size (BlinkChangesTheImageMeasurably keeps that true), a 1 degree yaw by ~1.
constexpr double kGoldenMax = 96;
constexpr double kGoldenMean = 0.05;
const cv::Size kGoldenSize{256, 320};

using testing::weightsFor;

class DefaultHeadRender : public GlTest {
 protected:
  void SetUp() override {
    GlTest::SetUp();
    if (HasFatalFailure()) return;
    auto m = avatar::loadGltf(testing::defaultAvatarPath());
    ASSERT_TRUE(m) << m.error().message;
    model_ = std::move(*m);
    RenderOptions options;
    options.margin = 0.8f;  // the face fills the frame
    // The goldens were drawn with 4x MSAA; the default is off on a software renderer (what
    // llvmpipe gives here), whose image differs at every edge (mean ~0.4 on these goldens).
    options.msaaSamples = 4;
    auto r = AvatarRenderer::create(model_, kGoldenSize, options);
    ASSERT_TRUE(r) << r.error().message;
    renderer_ = std::move(*r);
  }
  avatar::AvatarModel model_;
  std::unique_ptr<AvatarRenderer> renderer_;
};

TEST_F(DefaultHeadRender, NeutralFrontMatchesGolden) {
  cv::Mat img = renderer_->render(weightsFor(model_, {}), {});
  testing::expectMatchesGolden(img, "default_head_neutral", kGoldenMax, kGoldenMean);
}

TEST_F(DefaultHeadRender, SmileTurnedMatchesGolden) {
  cv::Mat img = renderer_->render(
      weightsFor(model_, {{"mouthSmileLeft", 1}, {"mouthSmileRight", 1}, {"cheekSquintLeft", 0.5f},
                          {"cheekSquintRight", 0.5f}, {"eyeBlinkLeft", 1}}),
      {20.05f, 0, 0});  // degrees: 0.35 rad
  testing::expectMatchesGolden(img, "default_head_smile_wink_yaw20", kGoldenMax, kGoldenMean);
}

TEST_F(DefaultHeadRender, SurpriseNoddingMatchesGolden) {
  cv::Mat img = renderer_->render(
      weightsFor(model_, {{"jawOpen", 0.7f}, {"browInnerUp", 1}, {"browOuterUpLeft", 0.8f},
                          {"browOuterUpRight", 0.8f}, {"eyeWideLeft", 1}, {"eyeWideRight", 1}}),
      {-11.46f, 14.32f, 8.59f});  // degrees: -0.2, 0.25, 0.15 rad
  testing::expectMatchesGolden(img, "default_head_surprise_pose", kGoldenMax, kGoldenMean);
}

TEST_F(DefaultHeadRender, BlinkChangesTheImageMeasurably) {
  // Guards the golden thresholds above: a blink must exceed them.
  cv::Mat open = renderer_->render(weightsFor(model_, {}), {}).clone();
  cv::Mat closed = renderer_->render(weightsFor(model_, {{"eyeBlinkLeft", 1}}), {});
  const testing::ImageDiff d = testing::diff(open, closed);
  std::printf("blink: mean %.3f max %.0f\n", d.meanDiff, d.maxDiff);
  EXPECT_GT(d.meanDiff, 2 * kGoldenMean);
  EXPECT_GT(d.maxDiff, kGoldenMax);
}

TEST_F(DefaultHeadRender, GpuBlendingMatchesCpuBlendedMesh) {
  const auto w = weightsFor(model_, {{"jawOpen", 0.6f}, {"mouthSmileLeft", 0.8f},
                                     {"browDownRight", 0.5f}, {"eyeLookUpLeft", 1}});
  cv::Mat gpu = renderer_->render(w, {}).clone();
  avatar::AvatarModel baked = model_;
  for (auto& mesh : baked.meshes)
    for (auto& p : mesh.primitives) {
      for (const auto& t : p.targets)
        for (size_t i = 0; i < p.positions.size(); ++i) {
          p.positions[i] += w[t.channel] * t.positionDelta[i];
          p.normals[i] += w[t.channel] * t.normalDelta[i];
        }
      p.targets.clear();  // nothing left for the GPU to blend
    }
  // Same framing: keep the target meshes' bounds by framing the whole (identical) model.
  RenderOptions whole;
  whole.framing = Framing::kWholeModel;
  auto a = AvatarRenderer::create(model_, kGoldenSize, whole);
  auto b = AvatarRenderer::create(baked, kGoldenSize, whole);
  ASSERT_TRUE(a && b);
  cv::Mat viaGpu = (*a)->render(w, {}).clone();
  cv::Mat viaCpu = (*b)->render({}, {});
  const testing::ImageDiff d = testing::diff(viaGpu, viaCpu);
  // Float summation order differs (GPU loop vs. CPU loop): sub-pixel vertex differences only.
  EXPECT_LT(d.meanDiff, 0.05);
  EXPECT_GT(testing::diff(viaGpu, (*b)->render(weightsFor(model_, {}), {1.15f, 0, 0})).meanDiff, 0.3);
}

// Pixel rectangle covering the world-space bounds of the named mesh.
cv::Rect meshRect(const avatar::AvatarModel& m, const AvatarRenderer& r, const std::string& name) {
  float x0 = std::numeric_limits<float>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& node : m.nodes) {
    if (node.mesh < 0 || m.meshes[node.mesh].name != name) continue;
    for (const auto& p : m.meshes[node.mesh].primitives)
      for (size_t v = 0; v < p.vertexCount(); ++v) {
        auto w = avatar::transformPoint(node.world, {p.positions[3 * v], p.positions[3 * v + 1],
                                                     p.positions[3 * v + 2]});
        auto px = r.project(w);
        x0 = std::min(x0, px[0]), x1 = std::max(x1, px[0]);
        y0 = std::min(y0, px[1]), y1 = std::max(y1, px[1]);
      }
  }
  return cv::Rect(cv::Point(int(x0), int(y0)), cv::Point(int(x1) + 1, int(y1) + 1)) &
         cv::Rect(0, 0, r.size().width, r.size().height);
}

TEST_F(GlTest, ReadyPlayerMeJawOpenOpensTheMouth) {
  auto m = avatar::loadGltf(MIMIC_SHARED_DIR "/avatars/rpm_brunette_arkit.glb");
  ASSERT_TRUE(m) << m.error().message;
  auto r = AvatarRenderer::create(*m, {400, 400});
  ASSERT_TRUE(r) << r.error().message;
  cv::Mat closed = (*r)->render(weightsFor(*m, {}), {}).clone();
  cv::Mat open = (*r)->render(weightsFor(*m, {{"jawOpen", 1}}), {}).clone();
  if (const char* dir = std::getenv("MIMIC_RENDER_PREVIEW")) {
    cv::imwrite(std::string(dir) + "/rpm_closed.png", closed);
    cv::imwrite(std::string(dir) + "/rpm_open.png", open);
  }
  const cv::Rect mouth = meshRect(*m, **r, "Wolf3D_Teeth");
  ASSERT_GT(mouth.area(), 100) << "teeth not in view";
  const cv::Rect around(mouth.x - mouth.width / 2, mouth.y, mouth.width * 2, mouth.height * 3);
  const cv::Rect region = around & cv::Rect(0, 0, 400, 400);
  // The mouth region changes a lot (dark opening, teeth); the forehead does not move at all.
  EXPECT_GT(testing::diff(open(region), closed(region)).meanDiff, 8.0);
  const cv::Rect forehead(mouth.x, std::max(0, mouth.y - 3 * mouth.height), mouth.width, mouth.height);
  EXPECT_LT(testing::diff(open(forehead), closed(forehead)).meanDiff, 0.5);
}

TEST_F(GlTest, FacecapAndRobotRender) {
  for (const char* file : {"facecap_meshopt.glb", "robot_expressive_cc0.glb"}) {
    auto m = avatar::loadGltf(std::string(MIMIC_SHARED_DIR "/avatars/") + file);
    ASSERT_TRUE(m) << m.error().message;
    auto r = AvatarRenderer::create(*m, {256, 256});
    ASSERT_TRUE(r) << r.error().message;
    std::vector<float> w(m->channels.size(), 0.0f);
    cv::Mat rest = (*r)->render(w, {}).clone();
    w.assign(w.size(), 1.0f);
    cv::Mat morphed = (*r)->render(w, {}).clone();
    if (const char* dir = std::getenv("MIMIC_RENDER_PREVIEW"))
      cv::imwrite(std::string(dir) + "/" + file + ".png", morphed);
    // Something is drawn over the background gradient, and the morphs change it.
    cv::Mat grey;
    cv::cvtColor(rest, grey, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(grey > 90), 256 * 256 / 20) << file;
    EXPECT_GT(testing::diff(rest, morphed).meanDiff, 0.5) << file;
  }
}

}  // namespace
}  // namespace mimic::render
