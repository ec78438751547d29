// Retargeting speed (issue 11 item 7): the map A (human appearance -> avatar morph weights) plus
// the CPU morph evaluation of a 56k-vertex face mesh, the size of the thesis's avatar (4.2: it
// needed 20 ms a frame). The person is calibrated (in the benchmark's set-up, untimed) from
// the Pexels sad-to-joy recording's first 300 frames, the map is built onto the generated
// default head, and its 52 ARKit weights
// drive a synthetic 56,169-vertex mesh with one morph target per channel, each moving a
// smooth patch of about 8 % of the vertices (facial targets are local).
// Run: build/bench/mimic_bench --benchmark_filter=Retarget
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "analysis/person_model/calibration.h"
#include "avatar/model/default_head.h"
#include "avatar/model/morph_blend.h"
#include "avatar/retarget/retarget_map.h"
#include "capture/video_file_source.h"

namespace {

using namespace mimic;

avatar::AvatarModel syntheticFaceMesh(const std::vector<avatar::MorphChannel>& channels) {
  constexpr int kSide = 237;  // 237^2 = 56,169 vertices
  avatar::AvatarModel m;
  m.channels = channels;
  avatar::Primitive p;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const float u = x / float(kSide - 1) - 0.5f, v = y / float(kSide - 1) - 0.5f;
      p.positions.insert(p.positions.end(), {u, v, 0.3f * std::cos(2.f * u) * std::cos(2.f * v)});
    }
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> centre(-0.35f, 0.35f);
  const float radius = 0.16f;  // pi r^2 ~ 8 % of the unit square
  for (size_t c = 0; c < channels.size(); ++c) {
    avatar::MorphTarget t;
    t.channel = static_cast<int>(c);
    t.positionDelta.assign(p.positions.size(), 0.f);
    const float cx = centre(rng), cy = centre(rng);
    for (size_t i = 0; i < p.vertexCount(); ++i) {
      const float dx = p.positions[3 * i] - cx, dy = p.positions[3 * i + 1] - cy;
      const float r2 = (dx * dx + dy * dy) / (radius * radius);
      if (r2 >= 1) continue;
      const float fall = (1 - r2) * (1 - r2);
      t.positionDelta[3 * i] = 0.01f * fall;
      t.positionDelta[3 * i + 1] = -0.02f * fall;
      t.positionDelta[3 * i + 2] = 0.005f * fall;
    }
    p.targets.push_back(std::move(t));
  }
  m.meshes.push_back({"face", {std::move(p)}});
  return m;
}

void BM_Retarget56k(benchmark::State& state) {
  analysis::CalibrationOptions options;
  options.maxFramesRead = 300;
  options.progress = false;
  const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/pexels_langer_sad_to_joy.mp4";
  auto source = capture::VideoFileSource::open(video, capture::Pacing::kFast);
  if (!source) return state.SkipWithError(source.error().message.c_str());
  auto person = analysis::calibratePerson(**source, video, core::TrackerConfig{}, options, nullptr);
  if (!person) return state.SkipWithError(person.error().message.c_str());
  const avatar::AvatarModel head = avatar::toAvatarModel(avatar::buildDefaultHead());
  auto retargeter = avatar::LandmarkRetargeter::create(head);
  if (!retargeter) return state.SkipWithError(retargeter.error().message.c_str());
  auto map = avatar::RetargetMap::build(*person, analysis::AamModel(person->aam), *retargeter);
  if (!map) return state.SkipWithError(map.error().message.c_str());
  const avatar::MorphBlender blender(syntheticFaceMesh(head.channels));
  std::vector<float> weights(head.channels.size()), vertices(3 * blender.vertexCount());
  Eigen::Index frame = 0;
  int active = 0;
  for (auto _ : state) {
    const Eigen::VectorXf& c = person->corpus.col(frame++ % person->corpus.cols());
    map->apply(c, weights);
    blender.blend(weights, vertices);
    benchmark::DoNotOptimize(vertices.data());
    for (float w : weights) active += w != 0;
  }
  state.counters["vertices"] = static_cast<double>(blender.vertexCount());
  state.counters["active_channels"] = double(active) / std::max<int64_t>(1, state.iterations());
  state.counters["regressors"] = map->regressors();
}
BENCHMARK(BM_Retarget56k)->Unit(benchmark::kMillisecond);

}  // namespace
