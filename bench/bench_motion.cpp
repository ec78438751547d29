// Motion models (thesis 5.3: "the dynamic simulation itself is time-efficient (approx. 30 us
// per frame)"); the aim here is under 3 us for one step of all 68 markers.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "avatar/motion/motion_models.h"

namespace {

using mimic::avatar::DynamicsParams;
using mimic::avatar::MotionModels;

// The shipped defaults when run from the source tree (config/dynamics_default.json), else the
// generic parameters (same structure: 68 markers, two axes where needed, AR(3) per cluster).
DynamicsParams benchParams(std::string* label) {
  if (auto p = mimic::avatar::loadDynamics("config/dynamics_default.json")) {
    *label = "shipped defaults";
    return *p;
  }
  *label = "generic parameters";
  return mimic::avatar::makeGenericDynamics();
}

// One display step that runs exactly one internal tick (dt = 1 / 25 s), noise on, targets
// changing every 20 steps (so the markers are always moving).
void BM_MotionStep68(benchmark::State& state) {
  std::string label;
  auto models = MotionModels::create(benchParams(&label), 1);
  if (!models) {
    state.SkipWithError(models.error().message.c_str());
    return;
  }
  state.SetLabel(label);
  const int n = models->axisCount();
  std::vector<double> a(n), b(n);
  for (int i = 0; i < n; ++i) {
    a[i] = 0.08 * std::sin(i);
    b[i] = -0.05 * std::cos(i);
  }
  const double dt = 1.0 / models->rateHz();
  int k = 0;
  for (auto _ : state) {
    models->step((k++ / 20) % 2 ? a : b, dt);
    benchmark::DoNotOptimize(models->displacements().data());
  }
  state.counters["axes"] = n;
}
BENCHMARK(BM_MotionStep68);

// A 60 Hz display step (0 or 1 tick, plus interpolation): the per-frame cost in practice.
void BM_MotionStep68Display60(benchmark::State& state) {
  std::string label;
  auto models = MotionModels::create(benchParams(&label), 1);
  if (!models) {
    state.SkipWithError(models.error().message.c_str());
    return;
  }
  state.SetLabel(label);
  std::vector<double> a(models->axisCount(), 0.05);
  for (auto _ : state) {
    models->step(a, 1.0 / 60.0);
    benchmark::DoNotOptimize(models->displacements().data());
  }
}
BENCHMARK(BM_MotionStep68Display60);

}  // namespace
