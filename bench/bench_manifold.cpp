// Costs of the person-model algorithms: manifold projection per frame, the 30-direction TSP
// embedding, AAM projection per frame, and dominant-direction detection on a corpus.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "analysis/aam/aam_model.h"
#include "analysis/aam/synthetic_face.h"
#include "analysis/manifold/angle_tsp.h"
#include "analysis/manifold/expression_manifold.h"

namespace {

using namespace mimic::analysis;

constexpr int kAppearanceDims = 30;

Eigen::MatrixXf randomMatrix(int r, int c, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n01;
  Eigen::MatrixXf m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = n01(rng);
  return m;
}

// A corpus of 3000 frames in 30D: a resting cluster and rays along 16 directions.
Eigen::MatrixXf corpus(int directions) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u01(0.f, 1.f);
  const Eigen::MatrixXf dirs = randomMatrix(kAppearanceDims, directions, 1) * 2.f;
  const Eigen::MatrixXf noise = randomMatrix(kAppearanceDims, 3000, 2) * 0.05f;
  Eigen::MatrixXf x = noise;
  for (int j = 600; j < 3000; ++j) x.col(j) += u01(rng) * dirs.col(j % directions);
  return x;
}

void BM_ManifoldProject(benchmark::State& state) {
  const int dim = static_cast<int>(state.range(0));
  const Eigen::MatrixXf x = corpus(16);
  DominantDirectionOptions o;
  o.neutralIndex = 0;
  auto dirs = findDominantDirections(x, o);
  if (!dirs) {
    state.SkipWithError(dirs.error().message.c_str());
    return;
  }
  auto fan = buildSimplexFan(*dirs, dim);
  if (!fan) {
    state.SkipWithError(fan.error().message.c_str());
    return;
  }
  const ExpressionManifold m(*fan);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(m.project(x.col(k++ % x.cols())));
  state.counters["directions"] = dirs->numDirections();
  state.counters["simplices"] = m.numSimplices();
}
BENCHMARK(BM_ManifoldProject)->Arg(2)->Arg(3)->Arg(6)->Unit(benchmark::kMicrosecond);

void BM_TspEmbedding30(benchmark::State& state) {
  const Eigen::MatrixXf d = randomMatrix(kAppearanceDims, 30, 7);
  for (auto _ : state) benchmark::DoNotOptimize(solveTspHeuristic(angleMatrix(d)));
}
BENCHMARK(BM_TspEmbedding30)->Unit(benchmark::kMillisecond);

void BM_DominantDirections3000(benchmark::State& state) {
  const Eigen::MatrixXf x = corpus(16);
  for (auto _ : state) benchmark::DoNotOptimize(findDominantDirections(x));
}
BENCHMARK(BM_DominantDirections3000)->Unit(benchmark::kMillisecond);

AamModel syntheticAam(std::vector<AamSample>& samples) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n01;
  for (int i = 0; i < 40; ++i) {
    AamSample s;
    s.landmarksPx = syntheticFrontalFace(2.f, {160.f, 170.f});
    for (Eigen::Vector2d& p : s.landmarksPx)
      p = toVector2d(toPoint2f(p) + cv::Point2f(1.5f * n01(rng), 1.5f * n01(rng)));
    s.image = cv::Mat(340, 320, CV_8UC3);
    cv::randu(s.image, 0, 255);
    cv::GaussianBlur(s.image, s.image, {0, 0}, 4.0);
    samples.push_back(std::move(s));
  }
  AamOptions o;
  o.referenceWidthPx = 80;
  return buildAam(samples, o);
}

void BM_AamProject(benchmark::State& state) {
  std::vector<AamSample> samples;
  const AamModel model = syntheticAam(samples);
  int k = 0;
  for (auto _ : state) {
    const AamSample& s = samples[k++ % samples.size()];
    benchmark::DoNotOptimize(model.project(s.image, s.landmarksPx));
  }
  state.counters["pixels"] = model.numTexturePixels();
  state.counters["N_a"] = model.numAppearanceModes();
}
BENCHMARK(BM_AamProject)->Unit(benchmark::kMicrosecond);

}  // namespace
