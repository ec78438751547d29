// Headless render speed of the composed view at 1280x720: the default avatar rendered with GPU
// morph blending (Mesa llvmpipe under Xvfb in CI), composed with a camera frame, landmark mesh,
// manifold widget and HUD. Run: xvfb-run -a build/bench/mimic_bench --benchmark_filter=Render
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "avatar/model/default_head.h"
#include "render/gl/avatar_renderer.h"
#include "render/gl/gl_context.h"
#include "render/panels/view_composer.h"

namespace {

using namespace mimic;

void BM_RenderComposedView720p(benchmark::State& state) {
  auto context = render::GlContext::createHidden();
  if (!context) {
    state.SkipWithError(context.error().message.c_str());
    return;
  }
  const avatar::AvatarModel model = avatar::toAvatarModel(avatar::buildDefaultHead());
  render::ViewComposer composer({1280, 720});
  auto renderer = render::AvatarRenderer::create(model, composer.avatarRect().size());
  if (!renderer) {
    state.SkipWithError(renderer.error().message.c_str());
    return;
  }
  cv::Mat camera(480, 640, CV_8UC3, cv::Scalar(90, 100, 110)), avatarImage, out;
  cv::randu(camera, 0, 255);
  analysis::FaceFit face;
  face.status = analysis::FitStatus::kOk;
  for (int i = 0; i < analysis::kNumLandmarks; ++i)
    face.landmarksPx[i] = {320 + 100 * std::cos(i * 0.3f), 240 + 100 * std::sin(i * 0.2f)};
  render::ManifoldWidgetState disk;
  for (int i = 0; i < 6; ++i) disk.directions.push_back({i * 1.047f, "expr" + std::to_string(i)});
  std::vector<float> weights(model.channels.size(), 0.0f);
  int frame = 0;
  for (auto _ : state) {
    const float t = frame++ * 0.05f;
    weights[*model.findChannel("jawOpen")] = 0.5f + 0.5f * std::sin(t);
    weights[*model.findChannel("mouthSmileLeft")] = 0.5f + 0.5f * std::cos(t);
    weights[*model.findChannel("eyeBlinkLeft")] = std::fmod(t, 3.0f) < 0.3f ? 1.0f : 0.0f;
    (*renderer)->render(weights, {0.3f * std::sin(t), 0.1f * std::cos(t), 0}, avatarImage);
    disk.point = {0.6f * std::cos(t), 0.6f * std::sin(t)};
    disk.trail.push_back(disk.point);
    if (disk.trail.size() > 30) disk.trail.erase(disk.trail.begin());
    render::ViewInput in{&camera, &face, &avatarImage, &disk, {30, 42, "bench"}, "tracking", nullptr, nullptr, {}};
    composer.compose(in, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderComposedView720p)->Unit(benchmark::kMillisecond)->UseRealTime();


// The avatar panel alone, by MSAA sample count and panel width (height = 9/8 width; 640 is the
// 1280x720 view's right half): what the panel costs and how it scales with the pixel count.
void BM_RenderAvatarPanel(benchmark::State& state) {
  auto context = render::GlContext::createHidden();
  if (!context) {
    state.SkipWithError(context.error().message.c_str());
    return;
  }
  const avatar::AvatarModel model = avatar::toAvatarModel(avatar::buildDefaultHead());
  render::RenderOptions options;
  options.msaaSamples = static_cast<int>(state.range(0));
  const int width = static_cast<int>(state.range(1));
  auto renderer = render::AvatarRenderer::create(model, {width, width * 9 / 8}, options);
  if (!renderer) {
    state.SkipWithError(renderer.error().message.c_str());
    return;
  }
  std::vector<float> weights(model.channels.size(), 0.0f);
  cv::Mat image;
  int frame = 0;
  for (auto _ : state) {
    const float t = frame++ * 0.05f;
    weights[*model.findChannel("jawOpen")] = 0.5f + 0.5f * std::sin(t);
    weights[*model.findChannel("mouthSmileLeft")] = 0.5f + 0.5f * std::cos(t);
    (*renderer)->render(weights, {0.3f * std::sin(t), 0.1f * std::cos(t), 0}, image);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_RenderAvatarPanel)
    ->Args({4, 640})
    ->Args({1, 640})
    ->Args({4, 320})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
