// Calibration time per 1000 frames (issue 3): calibratePerson on the first 1000 frames of
// franck.webm (360x288): tracking every frame, then AAM, corpus projection, directions, fan,
// dimensionality study, reduced database, control map. Seconds per run; one iteration per
// repetition because a run takes several seconds.
// Run: build/bench/mimic_bench --benchmark_filter=Calibrat --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <string>

#include "analysis/person_model/calibration.h"

namespace {

void BM_Calibrate1000Frames(benchmark::State& state) {
  mimic::analysis::CalibrationOptions options;
  options.maxFramesRead = 1000;
  options.progress = false;
  const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/franck.webm";
  for (auto _ : state) {
    mimic::analysis::CalibrationStats stats;
    auto model = mimic::analysis::calibratePerson(video, mimic::core::TrackerConfig{}, options, &stats);
    if (!model) {
      state.SkipWithError(model.error().message.c_str());
      return;
    }
    state.counters["track_s"] = stats.trackSeconds;
    state.counters["model_s"] = stats.modelSeconds;
    state.counters["corpus"] = stats.corpusSize;
  }
}
BENCHMARK(BM_Calibrate1000Frames)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
