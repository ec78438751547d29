// Step 1 of calibration (calibration.h): tracking the recording, serially or in contiguous
// segments on several threads, into calibration samples.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "analysis/landmarks/face_tracker.h"
#include "analysis/person_model/calibration.h"

namespace mimic::analysis {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A grey crop with half a box of margin (the AAM only samples inside the landmarks), landmarks
// in the crop's pixels.
CalibrationSample cropSample(const capture::Frame& frame, const FaceObservation& obs) {
  const cv::Rect2f& b = obs.faceBoxPx;
  cv::Rect crop(cvFloor(b.x - 0.5f * b.width), cvFloor(b.y - 0.5f * b.height),
                cvCeil(2.f * b.width), cvCeil(2.f * b.height));
  crop &= cv::Rect(0, 0, frame.bgr.cols, frame.bgr.rows);
  CalibrationSample s;
  s.seq = frame.seq;
  cv::cvtColor(frame.bgr(crop), s.image, cv::COLOR_BGR2GRAY);
  for (int i = 0; i < kNumLandmarks; ++i)
    s.landmarksPx[i] = toVector2d(toPoint2f(obs.landmarksPx[i]) -
                                  cv::Point2f(static_cast<float>(crop.x),
                                              static_cast<float>(crop.y)));
  return s;
}

// One contiguous run of frames [begin, end) (end < 0: to the end of the stream) tracked by one
// tracker. Usable frames (ok, face box large enough) are counted from 0 within the segment; a
// segment whose stride phase is known (`phase` >= 0: the usable frames before it, mod stride)
// keeps only the serial choice, else every usable frame's crop with its segment index.
struct Segment {
  int64_t begin = 0, end = -1;
  int phase = 0;
  std::vector<FaceObservation> observations;  // when onObservation is set
  std::vector<CalibrationSample> samples;
  std::vector<int> usableIndex;  // parallel to samples
  int usable = 0;
  int framesRead = 0, framesTracked = 0, framesSmall = 0;
  std::atomic<int64_t> done{0};  // frames read, for the progress meter
  core::Result<void> result;
};

core::Result<void> trackSegment(capture::FrameSource& source, FaceTracker& tracker, int stride,
                                const CalibrationOptions& options, bool keepObservations,
                                Segment& seg) {
  for (int64_t skipped = 0; skipped < seg.begin; ++skipped) {
    auto next = source.next();
    if (!next) return std::unexpected(next.error());
    if (!next->has_value()) return {};  // shorter than expected: nothing left for this segment
  }
  for (int64_t index = seg.begin; seg.end < 0 || index < seg.end; ++index) {
    if (options.maxFramesRead > 0 && index >= options.maxFramesRead) break;
    auto next = source.next();
    if (!next) return std::unexpected(next.error());
    if (!next->has_value()) break;
    const capture::Frame& frame = **next;
    ++seg.framesRead;
    seg.done.store(seg.framesRead, std::memory_order_relaxed);
    const FaceObservation obs = tracker.track(frame.bgr, frame.seq, frame.timestampUs);
    if (keepObservations) seg.observations.push_back(obs);
    if (obs.status != TrackStatus::kOk) continue;
    ++seg.framesTracked;
    if (std::min(obs.faceBoxPx.width, obs.faceBoxPx.height) < options.minFaceBoxPx) {
      ++seg.framesSmall;
      continue;
    }
    const int u = seg.usable++;
    if (seg.phase >= 0 && (seg.phase + u) % stride != 0) continue;
    seg.samples.push_back(cropSample(frame, obs));
    seg.usableIndex.push_back(u);
  }
  return {};
}

int64_t expectedFrames(const capture::FrameSource& source, const CalibrationOptions& options) {
  int64_t expected = source.expectedFrameCount();
  if (options.maxFramesRead > 0 && (expected < 0 || expected > options.maxFramesRead))
    expected = options.maxFramesRead;
  return expected;
}

int strideFor(int64_t expected, const CalibrationOptions& options) {
  if (options.frameStride > 0) return options.frameStride;
  return expected > options.maxCorpusFrames
             ? static_cast<int>((expected + options.maxCorpusFrames - 1) /
                                options.maxCorpusFrames)
             : 1;
}

// Joins the tracked segments in order: the stride's phase of each later segment follows from
// the usable frames before it; the stats add up; onObservation sees every frame in order.
std::vector<CalibrationSample> joinSegments(std::vector<Segment>& segments, int stride,
                                            const CalibrationOptions& options,
                                            CalibrationStats& stats) {
  std::vector<CalibrationSample> samples;
  int usableBefore = 0;
  for (Segment& seg : segments) {
    if (options.onObservation)
      for (const FaceObservation& obs : seg.observations) options.onObservation(obs);
    for (size_t i = 0; i < seg.samples.size(); ++i) {
      if (seg.phase < 0 && (usableBefore + seg.usableIndex[i]) % stride != 0) continue;
      samples.push_back(std::move(seg.samples[i]));
    }
    usableBefore += seg.usable;
    stats.framesRead += seg.framesRead;
    stats.framesTracked += seg.framesTracked;
    stats.framesSmall += seg.framesSmall;
  }
  return samples;
}

// Tracks the segments, each on its own thread with its own source and tracker (segment 0 on
// `first`), meanwhile reporting progress from this thread; then joins them.
core::Result<std::vector<CalibrationSample>> trackSegments(
    std::vector<Segment>& segments, capture::FrameSource& first, const OpenFrameSource* open,
    FaceTracker& tracker, int64_t expected, int stride, const CalibrationOptions& options,
    CalibrationStats& stats) {
  const auto t0 = Clock::now();
  const bool keep = static_cast<bool>(options.onObservation);
  std::vector<std::future<core::Result<void>>> running;
  for (size_t k = 0; k < segments.size(); ++k) {
    std::unique_ptr<FaceTracker> own = k == 0 ? nullptr : tracker.clone();
    running.push_back(std::async(
        std::launch::async, [&, k, own = std::move(own)]() -> core::Result<void> {
          if (k == 0) return trackSegment(first, tracker, stride, options, keep, segments[0]);
          auto source = (*open)();
          if (!source) return std::unexpected(source.error());
          return trackSegment(**source, *own, stride, options, keep, segments[k]);
        }));
  }
  const bool showProgress = options.progress && options.onTrackingProgress;
  std::vector<core::Result<void>> results;
  for (auto& r : running) {
    while (r.wait_for(std::chrono::milliseconds(250)) != std::future_status::ready) {
      if (!showProgress) continue;
      int64_t done = 0;
      for (const Segment& seg : segments) done += seg.done.load(std::memory_order_relaxed);
      options.onTrackingProgress(done, expected, secondsSince(t0), false);
    }
    results.push_back(r.get());
  }
  for (const core::Result<void>& r : results)
    if (!r) return std::unexpected(r.error());
  std::vector<CalibrationSample> samples = joinSegments(segments, stride, options, stats);
  stats.trackSeconds = secondsSince(t0);
  if (showProgress)
    options.onTrackingProgress(stats.framesRead, stats.framesRead, stats.trackSeconds, true);
  return samples;
}

}  // namespace

core::Result<std::vector<CalibrationSample>> collectCalibrationSamples(
    capture::FrameSource& source, const core::TrackerConfig& config,
    const CalibrationOptions& options, CalibrationStats* statsOut) {
  CalibrationStats local;
  CalibrationStats& stats = statsOut ? *statsOut : local;
  auto tracker = FaceTracker::create(config);
  if (!tracker) return std::unexpected(tracker.error());
  const int64_t expected = expectedFrames(source, options);
  std::vector<Segment> segments(1);
  return trackSegments(segments, source, nullptr, **tracker, expected,
                       strideFor(expected, options), options, stats);
}

core::Result<std::vector<CalibrationSample>> collectCalibrationSamples(
    const OpenFrameSource& open, const core::TrackerConfig& config,
    const CalibrationOptions& options, CalibrationStats* statsOut) {
  CalibrationStats local;
  CalibrationStats& stats = statsOut ? *statsOut : local;
  auto first = open();
  if (!first) return std::unexpected(first.error());
  auto tracker = FaceTracker::create(config);
  if (!tracker) return std::unexpected(tracker.error());
  const int64_t expected = expectedFrames(**first, options);
  int threads = options.trackingThreads;
  if (threads <= 0) threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
  if (expected < 0) threads = 1;  // no length to split
  threads = static_cast<int>(std::clamp<int64_t>(expected / kMinSegmentFrames, 1, threads));
  std::vector<Segment> segments(static_cast<size_t>(threads));
  for (int k = 0; k < threads; ++k) {
    segments[k].begin = expected * k / threads;
    segments[k].end = k + 1 < threads ? expected * (k + 1) / threads : -1;
    segments[k].phase = k == 0 ? 0 : -1;
  }
  return trackSegments(segments, **first, &open, **tracker, expected,
                       strideFor(expected, options), options, stats);
}

}  // namespace mimic::analysis
