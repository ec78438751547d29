// Calibration time per 1000 frames (issues 3 and 10): calibratePerson on the first 1000 frames
// of franck.webm (360x288): tracking every frame, then the 3D shape model, AAM, the fitter's
// pass over the corpus, directions, fan, dimensionality study, reduced database, control map. Seconds per run; one iteration per
// repetition because a run takes several seconds. The argument is CalibrationOptions::
// trackingThreads: /1 tracks serially (as before issue 26), /2 in two segments at once.
// Run: build/bench/mimic_bench --benchmark_filter=Calibrat --benchmark_repetitions=3
// The whole of franck.webm, as a user runs it: bench/calibrate.sh.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "analysis/person_model/calibration.h"
#include "capture/video_file_source.h"

namespace {

void BM_Calibrate1000Frames(benchmark::State& state) {
  mimic::analysis::CalibrationOptions options;
  options.maxFramesRead = 1000;
  options.progress = false;
  options.trackingThreads = static_cast<int>(state.range(0));
  const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/franck.webm";
  for (auto _ : state) {
    mimic::analysis::CalibrationStats stats;
    const mimic::analysis::OpenFrameSource open =
        [&]() -> mimic::core::Result<std::unique_ptr<mimic::capture::FrameSource>> {
      auto source = mimic::capture::VideoFileSource::open(video, mimic::capture::Pacing::kFast);
      if (!source) return std::unexpected(source.error());
      return std::unique_ptr<mimic::capture::FrameSource>(std::move(*source));
    };
    auto model = mimic::analysis::calibratePerson(open, video, mimic::core::TrackerConfig{},
                                                  options, &stats);
    if (!model) {
      state.SkipWithError(model.error().message.c_str());
      return;
    }
    state.counters["track_s"] = stats.trackSeconds;
    state.counters["model_s"] = stats.modelSeconds;
    state.counters["fit_s"] = stats.fitSeconds;
    state.counters["corpus"] = stats.corpusSize;
  }
}
BENCHMARK(BM_Calibrate1000Frames)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
