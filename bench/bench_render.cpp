// Headless render speed of the composed view at 1280x720: the default avatar rendered with the
// renderer's automatic choices (on Mesa llvmpipe: CPU morph blending, no MSAA), composed with a camera frame, landmark mesh,
// manifold widget and HUD. Run: env -u DISPLAY build/bench/mimic_bench --benchmark_filter=Render
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "avatar/model/default_head.h"
#include "render/gl/avatar_renderer.h"
#include "render/frame_sink.h"
#include "render/gl/gl_context.h"
#include "render/panels/view_composer.h"

namespace {

using namespace mimic;

// The composed view's inputs, the same in every benchmark: a tracked face whose 68 landmarks lie
// on a curve over the 640x480 camera frame, and a disk with six directions.
analysis::FaceFit benchFace() {
  analysis::FaceFit face;
  face.status = analysis::FitStatus::kOk;
  for (int i = 0; i < analysis::kNumLandmarks; ++i)
    face.landmarksPx[i] = {320 + 100 * std::cos(i * 0.3f), 240 + 100 * std::sin(i * 0.2f)};
  return face;
}

render::ManifoldWidgetState benchDisk() {
  render::ManifoldWidgetState disk;
  for (int i = 0; i < 6; ++i) disk.directions.push_back({i * 1.047f, "expr" + std::to_string(i)});
  return disk;
}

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
  const analysis::FaceFit face = benchFace();
  render::ManifoldWidgetState disk = benchDisk();
  std::vector<float> weights(model.channels.size(), 0.0f);
  int frame = 0;
  for (auto _ : state) {
    const float t = frame++ * 0.05f;
    weights[*model.findChannel("jawOpen")] = 0.5f + 0.5f * std::sin(t);
    weights[*model.findChannel("mouthSmileLeft")] = 0.5f + 0.5f * std::cos(t);
    weights[*model.findChannel("eyeBlinkLeft")] = std::fmod(t, 3.0f) < 0.3f ? 1.0f : 0.0f;
    (*renderer)->render(weights, {17.2f * std::sin(t), 5.7f * std::cos(t), 0}, avatarImage);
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
// CPU column: the whole process's CPU time (llvmpipe's rasteriser threads included), which a
// loaded machine inflates much less than the wall time.
BENCHMARK(BM_RenderComposedView720p)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The composition alone (no GL): camera panel with the landmark overlay, the avatar image
// copied into its half, disk widget, HUD.
void BM_ComposeView720p(benchmark::State& state) {
  render::ViewComposer composer({1280, 720});
  cv::Mat camera(480, 640, CV_8UC3), avatarImage(composer.avatarRect().size(), CV_8UC3), out;
  cv::randu(camera, 0, 255);
  cv::randu(avatarImage, 0, 255);
  const analysis::FaceFit face = benchFace();
  render::ManifoldWidgetState disk = benchDisk();
  int frame = 0;
  for (auto _ : state) {
    const float t = frame++ * 0.05f;
    disk.point = {0.6f * std::cos(t), 0.6f * std::sin(t)};
    render::ViewInput in{&camera, &face, &avatarImage, &disk, {30, 42, "bench"}, "tracking", nullptr, nullptr, {}};
    composer.compose(in, out);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_ComposeView720p)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// Encoding one composed 1280x720 view with the replay's default writer (OpenCV FFmpeg, mp4v).
void BM_EncodeView720p(benchmark::State& state) {
  const std::string path = "/tmp/mimic_bench_encode.mp4";
  auto sink = render::openVideoFileSink(path, "mp4v", 25, {1280, 720});
  if (!sink) return state.SkipWithError(sink.error().message.c_str());
  cv::Mat view(720, 1280, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::Mat camera = view(cv::Rect(0, 0, 640, 720));
  cv::randu(camera, 0, 255);  // a textured half, like the camera panel
  cv::circle(view, {960, 360}, 200, {80, 120, 200}, -1);
  int frame = 0;
  for (auto _ : state) {
    cv::line(view, {0, frame % 720}, {1279, frame % 720}, {255, 255, 255}, 2);  // frames differ
    ++frame;
    if (auto shown = (*sink)->show(view); !shown) return state.SkipWithError(shown.error().message.c_str());
  }
  (void)(*sink)->finish();
  std::remove(path.c_str());
}
BENCHMARK(BM_EncodeView720p)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();


// The avatar panel alone, by MSAA sample count, panel width (height = 9/8 width; 640 is the
// 1280x720 view's right half) and morph path (0 GPU vertex shader, 1 CPU blend + upload): what
// the panel costs, how it scales with the pixel count, and what each path costs.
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
  options.morph = state.range(2) ? render::MorphPath::kCpu : render::MorphPath::kGpu;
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
    (*renderer)->render(weights, {17.2f * std::sin(t), 5.7f * std::cos(t), 0}, image);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_RenderAvatarPanel)
    ->ArgNames({"msaa", "width", "cpuMorph"})
    ->Args({4, 640, 0})
    ->Args({1, 640, 0})
    ->Args({4, 640, 1})
    ->Args({1, 640, 1})
    ->Args({4, 320, 0})
    ->Args({1, 320, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
