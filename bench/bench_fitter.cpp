// The 2.5D AAM fitter against dlib's shape predictor on the same frames (issue 10): one
// warm-started fit per frame of single_face_smile.mp4 (640x360, 72 frames), each started from the
// previous frame's fitted state as the tracker does, next to the predictor run in the box the
// dlib tracker used on that frame; and the fitter's cost split (image preparation, warp sampling,
// update, composition with the 3D shape projection, final texture parameters).
//   mimic_bench --benchmark_filter='AamFit|ShapePredictor' --benchmark_repetitions=5
//               --benchmark_report_aggregates_only=true
// The person model is calibrated on the same recording at start-up (a few seconds).
#include <benchmark/benchmark.h>
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "analysis/landmarks/face_tracker.h"
#include "analysis/fitting/aam_fitter.h"
#include "analysis/fitting/fit_tracker.h"
#include "analysis/person_model/calibration.h"
#include "capture/video_file_source.h"

namespace {

using namespace mimic;

struct FitterBench {
  std::vector<cv::Mat> frames;
  std::vector<cv::Rect2f> predictorBoxes;     // dlib tracker's box per frame
  std::vector<analysis::ShapeState> states;   // the AAM tracker's fitted state per frame
  std::shared_ptr<const analysis::PersonModel> person;
  std::unique_ptr<analysis::AamFitter> fitter;
  std::string error;
};

const FitterBench& bench() {
  static const FitterBench b = [] {
    FitterBench out;
    const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
    auto source = capture::VideoFileSource::open(video, capture::Pacing::kFast);
    if (!source) {
      out.error = source.error().message;
      return out;
    }
    for (;;) {
      auto f = (*source)->next();
      if (!f || !f->has_value()) break;
      out.frames.push_back((**f).bgr.clone());
    }
    auto again = capture::VideoFileSource::open(video, capture::Pacing::kFast);
    analysis::CalibrationOptions options;
    options.progress = false;
    auto model = analysis::calibratePerson(**again, video, core::TrackerConfig{}, options);
    if (!model) {
      out.error = model.error().message;
      return out;
    }
    out.person = std::make_shared<const analysis::PersonModel>(std::move(*model));
    out.fitter = std::make_unique<analysis::AamFitter>(out.person->aam,
                                                       analysis::ShapeModel3D(out.person->shape3d));
    auto dlib = analysis::FaceTracker::create(core::TrackerConfig{});
    auto aam = analysis::FitTracker::create(core::TrackerConfig{}, out.person);
    if (!dlib || !aam) {
      out.error = "tracker";
      return out;
    }
    for (size_t i = 0; i < out.frames.size(); ++i) {
      const analysis::FaceObservation obs = (*dlib)->track(out.frames[i], int64_t(i), 0);
      out.predictorBoxes.push_back(obs.faceBoxPx);
      const analysis::FaceFit fit = (*aam)->track(out.frames[i], int64_t(i), 0);
      out.states.push_back((*aam)->lastFit().state);
      if (!fit.ok() || obs.status != analysis::TrackStatus::kOk) {
        out.error = "frame " + std::to_string(i) + " not tracked";
        return out;
      }
    }
    return out;
  }();
  return b;
}

bool ready(benchmark::State& state) {
  if (!bench().error.empty()) state.SkipWithError(bench().error.c_str());
  return bench().error.empty();
}

// One warm-started fit: frame i from frame i-1's fitted state.
void BM_AamFit(benchmark::State& state) {
  if (!ready(state)) return;
  const FitterBench& b = bench();
  analysis::AamFitScratch scratch;
  analysis::AamFitResult result;
  size_t i = 1;
  int64_t iterations = 0, fits = 0;
  for (auto _ : state) {
    b.fitter->fit(b.frames[i], b.states[i - 1], scratch, result);
    benchmark::DoNotOptimize(result.residual);
    iterations += result.iterations;
    ++fits;
    i = i + 1 < b.frames.size() ? i + 1 : 1;
  }
  state.counters["iterations"] = static_cast<double>(iterations) / std::max<int64_t>(1, fits);
  state.counters["pixels"] = b.fitter->numTexturePixels();
  state.counters["params"] = b.fitter->numParameters();
}
BENCHMARK(BM_AamFit)->Unit(benchmark::kMillisecond);

// dlib's predictor on the same frames, in the box the dlib tracker ran it on (its tracking path).
void BM_ShapePredictorSequence(benchmark::State& state) {
  if (!ready(state)) return;
  const FitterBench& b = bench();
  dlib::shape_predictor predictor;
  dlib::deserialize(core::TrackerConfig{}.landmarkModel) >> predictor;
  size_t i = 1;
  for (auto _ : state) {
    const dlib::cv_image<dlib::bgr_pixel> image(b.frames[i]);
    const cv::Rect2f& r = b.predictorBoxes[i];
    const dlib::rectangle box(std::lround(r.x), std::lround(r.y), std::lround(r.x + r.width) - 1,
                              std::lround(r.y + r.height) - 1);
    benchmark::DoNotOptimize(predictor(image, box));
    i = i + 1 < b.frames.size() ? i + 1 : 1;
  }
}
BENCHMARK(BM_ShapePredictorSequence)->Unit(benchmark::kMillisecond);

// Where a fit's time goes (microseconds per fit, averaged): image preparation (grey region and
// pyramid), warp sampling and normalisation, the update (project-out cost and dq = D e),
// composition and the 3D shape projection, and the final texture parameters.
void BM_AamFitCostSplit(benchmark::State& state) {
  if (!ready(state)) return;
  const FitterBench& b = bench();
  analysis::AamFitScratch scratch;
  scratch.timing = true;
  analysis::AamFitResult result;
  size_t i = 1;
  double image = 0, warp = 0, update = 0, compose = 0, finish = 0;
  int64_t fits = 0;
  for (auto _ : state) {
    b.fitter->fit(b.frames[i], b.states[i - 1], scratch, result);
    image += scratch.timings.imageNs;
    warp += scratch.timings.warpNs;
    update += scratch.timings.updateNs;
    compose += scratch.timings.composeNs;
    finish += scratch.timings.finishNs;
    ++fits;
    i = i + 1 < b.frames.size() ? i + 1 : 1;
  }
  const double n = 1e3 * std::max<int64_t>(1, fits);
  state.counters["image_us"] = image / n;
  state.counters["warp_us"] = warp / n;
  state.counters["update_us"] = update / n;
  state.counters["compose_us"] = compose / n;
  state.counters["finish_us"] = finish / n;
}
BENCHMARK(BM_AamFitCostSplit)->Unit(benchmark::kMillisecond);

}  // namespace
