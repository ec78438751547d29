#include "analysis/person_model/calibration.h"

#include <unistd.h>

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "analysis/face_tracker.h"
#include "analysis/manifold/expression_labels.h"
#include "capture/video_file_source.h"

namespace mimic::analysis {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Template in mm, x right, y down (image convention), z towards the camera.
struct TemplatePoint {
  int landmark;
  float x, y, z;
};
constexpr TemplatePoint kTemplate[] = {
    {30, 0.f, 0.f, 0.f},          // nose tip
    {8, 0.f, 330.f, -65.f},       // chin
    {36, -225.f, -170.f, -135.f}, // outer corner of the image-left eye
    {45, 225.f, -170.f, -135.f},  // outer corner of the image-right eye
    {48, -150.f, 150.f, -125.f},  // mouth corners
    {54, 150.f, 150.f, -125.f},
};
constexpr int kTemplateSize = static_cast<int>(std::size(kTemplate));

struct CorpusFrame {
  int64_t seq;
  cv::Mat grey;  // crop around the face
  Landmarks landmarks;  // in crop pixels
  HeadPose pose;
};

float median(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void printProgress(int64_t done, int64_t total, Clock::time_point t0) {
  const double elapsed = secondsSince(t0);
  if (total > 0) {
    const double eta = done > 0 ? elapsed / done * std::max<int64_t>(0, total - done) : 0;
    std::fprintf(stderr, "\rcalibrate: %lld/%lld frames (ETA %.0f s)   ",
                 static_cast<long long>(done), static_cast<long long>(total), eta);
  } else {
    std::fprintf(stderr, "\rcalibrate: %lld frames   ", static_cast<long long>(done));
  }
  std::fflush(stderr);
}

}  // namespace

HeadPose estimateHeadPose(const Landmarks& lm) {
  Eigen::Matrix<float, kTemplateSize, 3> X;
  Eigen::Matrix<float, kTemplateSize, 2> x;
  for (int i = 0; i < kTemplateSize; ++i) {
    X.row(i) << kTemplate[i].x, kTemplate[i].y, kTemplate[i].z;
    x.row(i) << lm[kTemplate[i].landmark].x, lm[kTemplate[i].landmark].y;
  }
  const Eigen::RowVector3f Xm = X.colwise().mean();
  const Eigen::RowVector2f xm = x.colwise().mean();
  X.rowwise() -= Xm;
  x.rowwise() -= xm;
  // x = X M^T with M 2x3 (scaled-orthographic rows, before orthonormalisation).
  const Eigen::Matrix<float, 3, 2> Mt = X.colPivHouseholderQr().solve(x);
  Eigen::Matrix<float, 2, 3> M = Mt.transpose();
  Eigen::JacobiSVD<Eigen::Matrix<float, 2, 3>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix<float, 2, 3> R =
      svd.matrixU() * Eigen::Matrix<float, 2, 3>::Identity() * svd.matrixV().transpose();
  const Eigen::Vector3f r1 = R.row(0).transpose(), r2 = R.row(1).transpose();
  const Eigen::Vector3f view = r1.cross(r2);  // camera optical axis in template coordinates
  const float z = std::max(std::abs(view.z()), 1e-6f);
  constexpr float kDeg = 180.f / 3.14159265f;
  return HeadPose{std::atan2(view.x(), z) * kDeg, std::atan2(view.y(), z) * kDeg};
}

core::Result<PersonModel> calibratePerson(const std::string& videoPath,
                                          const core::TrackerConfig& config,
                                          const CalibrationOptions& options,
                                          CalibrationStats* statsOut) {
  CalibrationStats stats;
  auto source = capture::VideoFileSource::open(videoPath, capture::Pacing::kFast);
  if (!source) return std::unexpected(source.error());
  auto tracker = FaceTracker::create(config);
  if (!tracker) return std::unexpected(tracker.error());

  int64_t expected = (*source)->expectedFrameCount();
  if (options.maxFramesRead > 0 && (expected < 0 || expected > options.maxFramesRead))
    expected = options.maxFramesRead;
  int stride = options.frameStride;
  if (stride <= 0)
    stride = expected > options.maxCorpusFrames
                 ? static_cast<int>((expected + options.maxCorpusFrames - 1) /
                                    options.maxCorpusFrames)
                 : 1;
  const bool showProgress = options.progress && isatty(STDERR_FILENO);

  std::vector<CorpusFrame> frames;
  int usable = 0;
  const auto t0 = Clock::now();
  auto lastPrint = t0;
  for (;;) {
    if (options.maxFramesRead > 0 && stats.framesRead >= options.maxFramesRead) break;
    auto next = (*source)->next();
    if (!next) return std::unexpected(next.error());
    if (!next->has_value()) break;
    const capture::Frame& frame = **next;
    ++stats.framesRead;
    const FaceObservation obs = (*tracker)->track(frame.bgr, frame.seq, frame.timestampUs);
    if (options.onObservation) options.onObservation(obs);
    if (showProgress && secondsSince(lastPrint) > 0.25) {
      printProgress(stats.framesRead, expected, t0);
      lastPrint = Clock::now();
    }
    if (obs.status != TrackStatus::kOk) continue;
    ++stats.framesTracked;
    if (std::min(obs.faceBoxPx.width, obs.faceBoxPx.height) < options.minFaceBoxPx) {
      ++stats.framesSmall;
      continue;
    }
    if (usable++ % stride != 0) continue;
    // Keep a grey crop with half a box of margin: the AAM only samples inside the landmarks.
    const cv::Rect2f& b = obs.faceBoxPx;
    cv::Rect crop(cvFloor(b.x - 0.5f * b.width), cvFloor(b.y - 0.5f * b.height),
                  cvCeil(2.f * b.width), cvCeil(2.f * b.height));
    crop &= cv::Rect(0, 0, frame.bgr.cols, frame.bgr.rows);
    CorpusFrame cf;
    cf.seq = frame.seq;
    cf.pose = estimateHeadPose(obs.landmarksPx);
    cv::cvtColor(frame.bgr(crop), cf.grey, cv::COLOR_BGR2GRAY);
    for (int i = 0; i < kNumLandmarks; ++i)
      cf.landmarks[i] = obs.landmarksPx[i] - cv::Point2f(static_cast<float>(crop.x),
                                                         static_cast<float>(crop.y));
    frames.push_back(std::move(cf));
  }
  stats.trackSeconds = secondsSince(t0);
  if (showProgress) {
    printProgress(stats.framesRead, stats.framesRead, t0);
    std::fprintf(stderr, "\n");
  }
  if (!frames.empty()) {
    HeadPose ref;
    if (options.poseRelativeToMedian) {
      std::vector<float> yaw, pitch;
      for (const CorpusFrame& f : frames) {
        yaw.push_back(f.pose.yawDeg);
        pitch.push_back(f.pose.pitchDeg);
      }
      ref = HeadPose{median(yaw), median(pitch)};
    }
    std::vector<CorpusFrame> kept;
    for (CorpusFrame& f : frames) {
      if (std::abs(f.pose.yawDeg - ref.yawDeg) > options.maxYawDeg ||
          std::abs(f.pose.pitchDeg - ref.pitchDeg) > options.maxPitchDeg) {
        ++stats.framesTurned;
        continue;
      }
      kept.push_back(std::move(f));
    }
    frames = std::move(kept);
  }
  if (static_cast<int>(frames.size()) > options.maxCorpusFrames) {
    std::vector<CorpusFrame> thinned;
    const double step = static_cast<double>(frames.size()) / options.maxCorpusFrames;
    for (int i = 0; i < options.maxCorpusFrames; ++i)
      thinned.push_back(std::move(frames[static_cast<size_t>(i * step)]));
    frames = std::move(thinned);
  }
  const int minFrames = std::max(options.directions.hullDims + 2, 10);
  if (static_cast<int>(frames.size()) < minFrames)
    return core::fail(videoPath + ": only " + std::to_string(frames.size()) +
                      " usable frames (need at least " + std::to_string(minFrames) + ")");

  const auto t1 = Clock::now();
  if (showProgress) std::fprintf(stderr, "calibrate: building the model from %zu frames\n",
                                 frames.size());
  PersonModel model;
  model.sourceVideo = videoPath;
  model.framesRead = stats.framesRead;
  std::vector<AamSample> samples;
  samples.reserve(frames.size());
  for (const CorpusFrame& f : frames) {
    samples.push_back(AamSample{f.grey, f.landmarks});
    model.corpusSeq.push_back(f.seq);
  }
  const AamModel aam = buildAam(samples, options.aam);
  const int n = static_cast<int>(frames.size());
  model.corpus.resize(aam.numAppearanceModes(), n);
  for (int i = 0; i < n; ++i) model.corpus.col(i) = aam.project(frames[i].grey, frames[i].landmarks);
  if (options.removePoseComponent) {
    // Least-squares linear map from the head pose (yaw, pitch) to the appearance vector, over
    // the corpus, then removed: what is left of c does not vary with the pose linearly, so
    // head turns do not become dominant directions.
    Eigen::MatrixXf pose(2, n);
    for (int i = 0; i < n; ++i)
      pose.col(i) << frames[i].pose.yawDeg, frames[i].pose.pitchDeg;
    model.poseMean = pose.rowwise().mean();
    pose.colwise() -= model.poseMean;
    const Eigen::MatrixXf centred = model.corpus.colwise() - model.corpus.rowwise().mean();
    Eigen::Matrix2f gram = pose * pose.transpose();
    gram.diagonal().array() += 1e-3f * n;  // degenerate when the head never moves
    model.poseToAppearance = centred * pose.transpose() * gram.inverse();
    model.corpus -= model.poseToAppearance * pose;
  }

  DominantDirectionOptions directionOptions = options.directions;
  if (options.neutralFrame >= 0) {
    int best = 0;
    for (int i = 1; i < n; ++i)
      if (std::llabs(model.corpusSeq[i] - options.neutralFrame) <
          std::llabs(model.corpusSeq[best] - options.neutralFrame))
        best = i;
    directionOptions.neutralIndex = best;
    if (model.corpusSeq[best] != options.neutralFrame)
      std::fprintf(stderr, "calibrate: frame %lld is not in the corpus; neutral = frame %lld\n",
                   static_cast<long long>(options.neutralFrame),
                   static_cast<long long>(model.corpusSeq[best]));
  }
  auto dirs = findDominantDirections(model.corpus, directionOptions);
  if (!dirs) return core::fail(videoPath + ": " + dirs.error().message);
  model.directions = std::move(*dirs);
  auto fan = buildSimplexFan(model.directions, 2);
  if (!fan) return core::fail(videoPath + ": " + fan.error().message);
  model.manifold = std::move(*fan);
  model.dimensionality =
      dimensionalityStudy(model.corpus, model.directions,
                          std::min(options.maxManifoldDimension, aam.numAppearanceModes()));
  model.reducedDatabase = selectReducedDatabase(model.corpus, model.directions.neutralIndex,
                                                options.reducedDatabaseSize);
  model.controlMap = fitControlMap(model.manifold, options.controlMapLambda).data();
  for (const ExpressionLabel& l : labelDirections(aam, model.directions))
    model.labels.push_back(l.label);
  model.aam = aam.data();

  stats.corpusSize = n;
  stats.modelSeconds = secondsSince(t1);
  if (statsOut) *statsOut = stats;
  return model;
}

}  // namespace mimic::analysis
