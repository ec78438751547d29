// Calibration's tracking step in contiguous segments on two threads against the serial pass,
// on a real recording (the first 620 frames of franck.webm: two segments of 310).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/person_model/calibration.h"
#include "capture/video_file_source.h"

namespace mimic::analysis {
namespace {

const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/franck.webm";

core::Result<std::unique_ptr<capture::FrameSource>> openVideo() {
  auto source = capture::VideoFileSource::open(kVideo, capture::Pacing::kFast);
  if (!source) return std::unexpected(source.error());
  return std::unique_ptr<capture::FrameSource>(std::move(*source));
}

struct Tracked {
  std::vector<FaceObservation> observations;
  std::vector<CalibrationSample> samples;
  CalibrationStats stats;
};

CalibrationOptions options(std::vector<FaceObservation>& observations, int threads) {
  CalibrationOptions o;
  o.maxFramesRead = 620;
  o.maxCorpusFrames = 100;  // stride 6: the later segment's phase must follow the first's
  o.trackingThreads = threads;
  o.onObservation = [&observations](const FaceObservation& obs) { observations.push_back(obs); };
  return o;
}

double meanDistance(const Shape68& a, const Shape68& b) {
  double d = 0;
  for (int i = 0; i < kNumLandmarks; ++i) d += (a[i] - b[i]).norm();
  return d / kNumLandmarks;
}

double maxDistance(const Shape68& a, const Shape68& b) {
  double d = 0;
  for (int i = 0; i < kNumLandmarks; ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

TEST(CalibrationTracking, TwoSegmentsGiveTheSerialTrackUpToTheSeam) {
  Tracked serial, parallel;
  {
    auto source = openVideo();
    ASSERT_TRUE(source) << source.error().message;
    auto samples = collectCalibrationSamples(**source, core::TrackerConfig{},
                                             options(serial.observations, 1), &serial.stats);
    ASSERT_TRUE(samples) << samples.error().message;
    serial.samples = std::move(*samples);
  }
  {
    auto samples = collectCalibrationSamples(openVideo, core::TrackerConfig{},
                                             options(parallel.observations, 2), &parallel.stats);
    ASSERT_TRUE(samples) << samples.error().message;
    parallel.samples = std::move(*samples);
  }
  constexpr int64_t kSeam = 310;  // 620 / 2, a multiple of redetectInterval (10), not of the stride
  ASSERT_EQ(serial.observations.size(), 620u);
  ASSERT_EQ(parallel.observations.size(), serial.observations.size());
  EXPECT_EQ(parallel.stats.framesRead, 620);
  int differing = 0, lastDiffering = -1;
  double worst = 0;
  std::vector<double> means;  // after the seam, per frame: mean over the 68 points
  for (size_t i = 0; i < serial.observations.size(); ++i) {
    const FaceObservation &s = serial.observations[i], &p = parallel.observations[i];
    ASSERT_EQ(p.seq, static_cast<int64_t>(i)) << "in frame order";
    ASSERT_EQ(p.status, s.status) << "frame " << i;
    const double d = s.status == TrackStatus::kOk ? maxDistance(s.landmarksPx, p.landmarksPx) : 0;
    if (static_cast<int64_t>(i) < kSeam) {
      ASSERT_EQ(d, 0.0) << "frame " << i << ": before the seam the tracks are the same";
      continue;
    }
    if (s.status == TrackStatus::kOk) means.push_back(meanDistance(s.landmarksPx, p.landmarksPx));
    if (d > 0) {
      ++differing;
      lastDiffering = static_cast<int>(i);
    }
    worst = std::max(worst, d);
  }
  ASSERT_FALSE(means.empty());
  std::sort(means.begin(), means.end());
  const double medianMean = means[means.size() / 2], worstMean = means.back();
  std::printf("after the seam: %d of %zu frames differ, the last at %d; mean point distance "
              "median %.2f px, worst %.2f px; largest point distance %.2f px; seams rejoined %d\n",
              differing, means.size(), lastDiffering, medianMean, worstMean, worst,
              parallel.stats.seamsRejoined);
  // Measured: median 0.60 px, worst frame 1.31 px (the face box is ~150 px): the same face,
  // the predictor run in boxes the validation detector placed a few pixels apart.
  EXPECT_LT(medianMean, 1.0);
  EXPECT_LT(worstMean, 3.0);
  EXPECT_EQ(parallel.stats.trackingSegments, 2);
  EXPECT_EQ(parallel.stats.framesTracked, serial.stats.framesTracked);
  EXPECT_EQ(parallel.stats.framesSmall, serial.stats.framesSmall);
  // The same frames chosen at the same stride across the seam; before it, the same crops.
  ASSERT_EQ(parallel.samples.size(), serial.samples.size());
  for (size_t i = 0; i < serial.samples.size(); ++i) {
    const CalibrationSample &s = serial.samples[i], &p = parallel.samples[i];
    ASSERT_EQ(p.seq, s.seq) << "sample " << i;
    if (s.seq >= kSeam) continue;
    EXPECT_EQ(maxDistance(s.landmarksPx, p.landmarksPx), 0.0) << "sample " << i;
    ASSERT_EQ(p.image.size(), s.image.size()) << "sample " << i;
    EXPECT_EQ(cv::norm(p.image, s.image, cv::NORM_INF), 0.0) << "sample " << i;
  }
}

}  // namespace
}  // namespace mimic::analysis
