// Step 1 of calibration (calibration.h): tracking the recording, serially or in contiguous
// segments on several threads, into calibration samples.
#include <algorithm>
#include <cstdint>
#include <atomic>
#include <chrono>
#include <future>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "analysis/landmarks/face_tracker.h"
#include "analysis/person_model/calibration.h"
#include "core/clock.h"

namespace mimic::analysis {
namespace {

using Clock = std::chrono::steady_clock;

using core::secondsSince;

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

// Frames a segment's tracker runs on past its end, into the next segment, looking for the frame
// where the next segment's tracker has re-anchored exactly as it did (see joinSegments).
constexpr int64_t kOverlapFrames = 60;

bool usableFrame(const FaceObservation& obs, const CalibrationOptions& options) {
  return obs.status == TrackStatus::kOk &&
         std::min(obs.faceBoxPx.width, obs.faceBoxPx.height) >= options.minFaceBoxPx;
}

// One contiguous run of frames [begin, end + overlap) (end < 0: to the end of the stream)
// tracked by one tracker: every frame's observation, and crops of the usable frames (ok, face
// box large enough) that may be chosen: in the first segment's own range only the serial
// stride's choice, elsewhere (phase unknown until the join) every usable frame's.
struct Segment {
  int64_t begin = 0, end = -1, overlap = 0;
  std::vector<FaceObservation> observations;
  std::vector<CalibrationSample> samples;  // by seq
  std::atomic<int64_t> done{0};            // frames read, for the progress meter
};

core::Result<void> trackSegment(capture::FrameSource& source, FaceTracker& tracker, int stride,
                                const CalibrationOptions& options, bool first, Segment& seg) {
  for (int64_t skipped = 0; skipped < seg.begin; ++skipped) {
    auto next = source.next();
    if (!next) return std::unexpected(next.error());
    if (!next->has_value()) return {};  // shorter than expected: nothing left for this segment
  }
  int usable = 0;
  for (int64_t index = seg.begin; seg.end < 0 || index < seg.end + seg.overlap; ++index) {
    if (options.maxFramesRead > 0 && index >= options.maxFramesRead) break;
    auto next = source.next();
    if (!next) {
      if (seg.end >= 0 && index >= seg.end) break;  // the next segment reports it
      return std::unexpected(next.error());
    }
    if (!next->has_value()) break;
    const capture::Frame& frame = **next;
    const FaceObservation& obs =
        seg.observations.emplace_back(tracker.track(frame.bgr, frame.seq, frame.timestampUs));
    seg.done.store(std::min<int64_t>(static_cast<int64_t>(seg.observations.size()),
                                     seg.end < 0 ? INT64_MAX : seg.end - seg.begin),
                   std::memory_order_relaxed);
    if (!usableFrame(obs, options)) continue;
    const bool own = seg.end < 0 || index < seg.end;
    if (first && own && usable++ % stride != 0) continue;
    seg.samples.push_back(cropSample(frame, obs));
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

bool sameObservation(const FaceObservation& a, const FaceObservation& b) {
  if (a.status != b.status || a.faceBoxPx != b.faceBoxPx) return false;
  for (int i = 0; i < kNumLandmarks; ++i)
    if (a.landmarksPx[i] != b.landmarksPx[i]) return false;
  return true;
}

// Where segment `next` takes over from `prev`: the first frame in prev's overlap where both
// trackers ran the detector and placed the same box and landmarks. A tracker's state after a
// detection is a function of that box and those landmarks only, so from that frame on `next`
// tracks exactly as the serial pass does. Without such a frame, `next` takes over at its begin.
int64_t takeOver(const Segment& prev, const Segment& next) {
  for (int64_t f = next.begin; f < prev.end + prev.overlap; ++f) {
    const size_t p = static_cast<size_t>(f - prev.begin), n = static_cast<size_t>(f - next.begin);
    if (p >= prev.observations.size() || n >= next.observations.size()) break;
    const FaceObservation &a = prev.observations[p], &b = next.observations[n];
    if (a.detectorRan && b.detectorRan && a.status == TrackStatus::kOk && sameObservation(a, b))
      return f;
  }
  return next.begin;
}

const CalibrationSample* findSample(const Segment& seg, int64_t seq) {
  auto it = std::lower_bound(seg.samples.begin(), seg.samples.end(), seq,
                             [](const CalibrationSample& s, int64_t q) { return s.seq < q; });
  return it != seg.samples.end() && it->seq == seq ? &*it : nullptr;
}

// Joins the tracked segments in frame order (each frame from the segment that owns it after the
// take-overs), choosing the samples at the serial stride; the stats add up; onObservation sees
// every frame in order.
std::vector<CalibrationSample> joinSegments(std::vector<Segment>& segments, int stride,
                                            const CalibrationOptions& options,
                                            CalibrationStats& stats, int64_t* seamsRejoined) {
  std::vector<CalibrationSample> samples;
  int usable = 0;
  int64_t from = 0;  // first frame taken from segment k
  for (size_t k = 0; k < segments.size(); ++k) {
    const Segment& seg = segments[k];
    int64_t to = INT64_MAX;  // first frame of the next segment's
    if (k + 1 < segments.size()) {
      to = takeOver(seg, segments[k + 1]);
      if (to > segments[k + 1].begin) ++*seamsRejoined;
    }
    for (int64_t f = from; f < to; ++f) {
      const size_t i = static_cast<size_t>(f - seg.begin);
      if (i >= seg.observations.size()) break;
      const FaceObservation& obs = seg.observations[i];
      if (options.onObservation) options.onObservation(obs);
      ++stats.framesRead;
      if (obs.status != TrackStatus::kOk) continue;
      ++stats.framesTracked;
      if (!usableFrame(obs, options)) {
        ++stats.framesSmall;
        continue;
      }
      if (usable++ % stride != 0) continue;
      if (const CalibrationSample* s = findSample(seg, obs.seq)) samples.push_back(*s);
    }
    from = to;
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
  std::vector<std::future<core::Result<void>>> running;
  for (size_t k = 0; k < segments.size(); ++k) {
    std::unique_ptr<FaceTracker> own = k == 0 ? nullptr : tracker.clone();
    running.push_back(std::async(
        std::launch::async, [&, k, own = std::move(own)]() -> core::Result<void> {
          if (k == 0) return trackSegment(first, tracker, stride, options, true, segments[0]);
          auto source = (*open)();
          if (!source) return std::unexpected(source.error());
          return trackSegment(**source, *own, stride, options, false, segments[k]);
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
  int64_t rejoined = 0;
  std::vector<CalibrationSample> samples =
      joinSegments(segments, stride, options, stats, &rejoined);
  stats.trackingSegments = static_cast<int>(segments.size());
  stats.seamsRejoined = static_cast<int>(rejoined);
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
    // Seams on the serial tracker's periodic validations (every redetectInterval frames from
    // frame 0, until a check fails): there the next tracker's first detection can agree.
    const int64_t interval = config.redetectInterval;
    segments[k].begin = expected * k / threads / interval * interval;
    segments[k].end = k + 1 < threads ? expected * (k + 1) / threads / interval * interval : -1;
    segments[k].overlap = k + 1 < threads ? kOverlapFrames : 0;
  }
  return trackSegments(segments, **first, &open, **tracker, expected,
                       strideFor(expected, options), options, stats);
}

}  // namespace mimic::analysis
