// Landmark tracker costs: the per-frame tracking path, a full-frame detection, the shape
// predictor alone, and a frame with no face. Medians (and mean, stddev) with
//   mimic_bench --benchmark_filter='Track|Detect|Shape' --benchmark_repetitions=5
//               --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "analysis/landmarks/face_tracker.h"

namespace {

using mimic::analysis::FaceTracker;
using mimic::analysis::TrackStatus;

// single_face_smile.mp4: 72 frames, 640x360, one frontal face (~180 px detector box).
const std::vector<cv::Mat>& smileFrames() {
  static const std::vector<cv::Mat> frames = [] {
    std::vector<cv::Mat> out;
    cv::VideoCapture capture(std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4");
    cv::Mat frame;
    while (capture.read(frame)) out.push_back(frame.clone());
    return out;
  }();
  return frames;
}

std::unique_ptr<FaceTracker> makeTracker(int redetectInterval) {
  mimic::core::TrackerConfig config;
  config.redetectInterval = redetectInterval;
  auto created = FaceTracker::create(config);
  if (!created) {
    std::fprintf(stderr, "%s\n", created.error().message.c_str());
    std::exit(1);
  }
  return std::move(*created);
}

bool haveFrames(benchmark::State& state) {
  if (smileFrames().empty()) state.SkipWithError("single_face_smile.mp4 not readable");
  return !smileFrames().empty();
}

// Frames in a loop, the track never lost; Arg = redetectInterval (1000: the pure tracking
// path, predictor only; 10: the default, validation amortised).
void BM_TrackFrame(benchmark::State& state) {
  if (!haveFrames(state)) return;
  const std::vector<cv::Mat>& frames = smileFrames();
  const auto tracker = makeTracker(static_cast<int>(state.range(0)));
  int64_t seq = 0;
  int lost = 0;
  for (auto _ : state) {
    const auto obs = tracker->track(frames[seq % frames.size()], seq, 0);
    lost += obs.status == TrackStatus::kLost ? 1 : 0;
    ++seq;
  }
  state.counters["lost"] = lost;
}
BENCHMARK(BM_TrackFrame)->Arg(1000)->Arg(10)->Unit(benchmark::kMillisecond);

// dlib's HOG detector on a 640x360 grey frame, as a full-frame detection runs it.
void BM_DetectFullFrame640x360(benchmark::State& state) {
  if (!haveFrames(state)) return;
  cv::Mat gray;
  cv::cvtColor(smileFrames()[0], gray, cv::COLOR_BGR2GRAY);
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  std::vector<dlib::rect_detection> detections;
  for (auto _ : state) {
    detector(dlib::cv_image<unsigned char>(gray), detections);
    benchmark::DoNotOptimize(detections.data());
  }
  state.counters["faces"] = static_cast<double>(detections.size());
}
BENCHMARK(BM_DetectFullFrame640x360)->Unit(benchmark::kMillisecond);

// The tracker reacquiring a face: grey conversion, full-frame detection, predictor.
void BM_TrackerReacquire640x360(benchmark::State& state) {
  if (!haveFrames(state)) return;
  const auto tracker = makeTracker(10);
  for (auto _ : state) {
    tracker->reset();
    benchmark::DoNotOptimize(tracker->track(smileFrames()[0], 0, 0));
  }
}
BENCHMARK(BM_TrackerReacquire640x360)->Unit(benchmark::kMillisecond);

// dlib's 68-point shape predictor on the colour frame, in the detector's box.
void BM_ShapePredictor(benchmark::State& state) {
  if (!haveFrames(state)) return;
  const dlib::cv_image<dlib::bgr_pixel> image(smileFrames()[0]);
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  const std::vector<dlib::rectangle> boxes = detector(image);
  if (boxes.empty()) {
    state.SkipWithError("no face in frame 0");
    return;
  }
  dlib::shape_predictor predictor;
  dlib::deserialize(mimic::core::TrackerConfig{}.landmarkModel) >> predictor;
  for (auto _ : state) benchmark::DoNotOptimize(predictor(image, boxes[0]));
}
BENCHMARK(BM_ShapePredictor)->Unit(benchmark::kMillisecond);

// A frame with no face: what every frame costs while the face is lost. Args = width,
// height; 360x288 (smaller than detectMaxSidePx) includes the upsampled retry.
void BM_TrackNoFace(benchmark::State& state) {
  const auto tracker = makeTracker(10);
  const cv::Mat blank(static_cast<int>(state.range(1)), static_cast<int>(state.range(0)), CV_8UC3,
                      cv::Scalar::all(40));
  for (auto _ : state) benchmark::DoNotOptimize(tracker->track(blank, 0, 0));
}
BENCHMARK(BM_TrackNoFace)
    ->Args({360, 288})
    ->Args({640, 360})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond);

}  // namespace
