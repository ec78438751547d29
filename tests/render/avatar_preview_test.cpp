// Not a check: with MIMIC_RENDER_PREVIEW=<dir> set, writes a contact sheet of the default head
// at several expressions and poses, for people to look at. Skipped otherwise.
#include <opencv2/imgproc.hpp>

#include "avatar/model/gltf_loader.h"
#include "render/gl/avatar_renderer.h"
#include "render_test_support.h"

namespace mimic::render {
namespace {

class AvatarPreview : public testing::GlTest {};

TEST_F(AvatarPreview, ContactSheet) {
  const char* dir = std::getenv("MIMIC_RENDER_PREVIEW");
  if (!dir) GTEST_SKIP() << "set MIMIC_RENDER_PREVIEW=<dir> to write previews";
  const char* file = std::getenv("MIMIC_RENDER_PREVIEW_MODEL");
  auto model = avatar::loadGltf(file ? file : testing::defaultAvatarPath());
  ASSERT_TRUE(model) << model.error().message;
  for (auto& w : model->warnings) std::printf("warning: %s\n", w.c_str());
  auto renderer = AvatarRenderer::create(*model, {400, 480});
  ASSERT_TRUE(renderer) << renderer.error().message;
  struct Shot { const char* label; std::vector<std::pair<const char*, float>> w; HeadRotation r; };
  std::vector<Shot> shots = {
      {"neutral", {}, {}},
      {"smile", {{"mouthSmileLeft", 1}, {"mouthSmileRight", 1}, {"cheekSquintLeft", 0.6f}, {"cheekSquintRight", 0.6f}}, {}},
      {"jawOpen", {{"jawOpen", 1}}, {}},
      {"surprise", {{"browInnerUp", 1}, {"browOuterUpLeft", 1}, {"browOuterUpRight", 1}, {"eyeWideLeft", 1}, {"eyeWideRight", 1}, {"jawOpen", 0.5f}}, {}},
      {"angry", {{"browDownLeft", 1}, {"browDownRight", 1}, {"noseSneerLeft", 0.7f}, {"noseSneerRight", 0.7f}, {"mouthPressLeft", 0.6f}, {"mouthPressRight", 0.6f}, {"eyeSquintLeft", 0.6f}, {"eyeSquintRight", 0.6f}}, {}},
      {"sad", {{"browInnerUp", 0.9f}, {"mouthFrownLeft", 1}, {"mouthFrownRight", 1}, {"mouthRollLower", 0.3f}}, {}},
      {"blink", {{"eyeBlinkLeft", 1}, {"eyeBlinkRight", 1}}, {}},
      {"pucker", {{"mouthPucker", 1}}, {}},
      {"funnel", {{"mouthFunnel", 1}, {"jawOpen", 0.2f}}, {}},
      {"yaw30", {}, {30.f, 0, 0}},
      {"pitch+roll", {{"mouthSmileLeft", 0.6f}}, {-14.3f, 14.3f, 11.5f}},
      {"profile", {}, {90.f, 0, 0}},
  };
  std::vector<cv::Mat> tiles;
  for (const auto& s : shots) {
    std::vector<float> weights(model->channels.size(), 0.0f);
    for (auto [name, w] : s.w)
      if (auto c = model->findChannel(name)) weights[*c] = w;
    cv::Mat img = (*renderer)->render(weights, s.r).clone();
    cv::putText(img, s.label, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {255, 255, 255}, 2);
    tiles.push_back(img);
  }
  std::vector<cv::Mat> rows;
  for (size_t i = 0; i < tiles.size(); i += 4) {
    cv::Mat row;
    cv::hconcat(std::vector<cv::Mat>(tiles.begin() + i, tiles.begin() + std::min(i + 4, tiles.size())), row);
    rows.push_back(row);
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  cv::imwrite(std::string(dir) + "/sheet.png", sheet);
  RenderOptions close;
  close.margin = 0.62f;
  auto closeUp = AvatarRenderer::create(*model, {800, 800}, close);
  ASSERT_TRUE(closeUp);
  std::vector<float> weights(model->channels.size(), 0.0f);
  if (const char* one = std::getenv("MIMIC_RENDER_PREVIEW_WEIGHT"))
    if (auto c = model->findChannel(one)) weights[*c] = 1;
  cv::imwrite(std::string(dir) + "/closeup.png", (*closeUp)->render(weights, {}));
}

}  // namespace
}  // namespace mimic::render
