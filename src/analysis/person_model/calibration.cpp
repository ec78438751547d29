#include "analysis/person_model/calibration.h"

#include <unistd.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "analysis/fitting/face_template_3d.h"
#include "core/clock.h"
#include "analysis/manifold/expression_labels.h"

namespace mimic::analysis {
namespace {

using Clock = std::chrono::steady_clock;

using core::secondsSince;

float median(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

float quantile(std::vector<float> v, float q) {
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5f));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

namespace {

// Step 1's result: the 3D shape model (2.5D) and every sample's fitted state, or no model; and
// every sample's head pose (yaw, pitch: of the 3D fit, or the legacy six-point pose).
struct SampleShapes {
  std::optional<ShapeModel3D> shape3d;
  std::vector<ShapeState> states;
  std::vector<Eigen::Vector2f> poses;
};

// Step 1: the 3D shape model by non-rigid structure from motion, and every sample's pose and 3D
// shape (2.5D); or, with poseFree = false, only the legacy pose.
core::Result<SampleShapes> fitSampleShapes(const std::vector<CalibrationSample>& samples,
                                           const std::string& name,
                                           const CalibrationOptions& options,
                                           CalibrationStats& stats) {
  SampleShapes out;
  out.states.resize(samples.size());
  out.poses.resize(samples.size());
  if (!options.poseFree) {
    for (size_t i = 0; i < samples.size(); ++i)
      out.poses[i] = legacyYawPitch(samples[i].landmarksPx);
    return out;
  }
  std::vector<Eigen::VectorXf> tracks;
  tracks.reserve(samples.size());
  for (const CalibrationSample& s : samples) tracks.push_back(toShapeVector(s.landmarksPx));
  auto sfm = buildShapeModel3D(tracks, genericFaceTemplate3d(), options.sfm);
  if (!sfm) return core::fail(name + ": " + sfm.error().message);
  out.shape3d.emplace(std::move(sfm->model));
  stats.shapeModes3d = out.shape3d->numModes();
  stats.sfmRmsPx = sfm->rmsPx;
  ShapeFitScratch scratch;
  for (size_t i = 0; i < samples.size(); ++i) {
    out.states[i] = out.shape3d->fitLandmarks(tracks[i], scratch);
    const HeadPose p = out.states[i].pose();
    out.poses[i] = {p.yawDeg, p.pitchDeg};
  }
  return out;
}

// Step 2: head pose is not an expression: the indices of the samples within the pose thresholds
// (relative to the median pose unless told otherwise), thinned to at most maxCorpusFrames.
std::vector<size_t> selectCorpus(const std::vector<Eigen::Vector2f>& poses,
                                 const CalibrationOptions& options, CalibrationStats& stats) {
  Eigen::Vector2f ref = Eigen::Vector2f::Zero();
  if (options.poseRelativeToMedian) {
    std::vector<float> yaw, pitch;
    for (const Eigen::Vector2f& p : poses) {
      yaw.push_back(p.x());
      pitch.push_back(p.y());
    }
    ref = {median(yaw), median(pitch)};
  }
  std::vector<size_t> keep;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (std::abs(poses[i].x() - ref.x()) > options.maxYawDeg ||
        std::abs(poses[i].y() - ref.y()) > options.maxPitchDeg) {
      ++stats.framesTurned;
      continue;
    }
    keep.push_back(i);
  }
  if (static_cast<int>(keep.size()) > options.maxCorpusFrames) {
    std::vector<size_t> thinned;
    const double step = static_cast<double>(keep.size()) / options.maxCorpusFrames;
    for (int i = 0; i < options.maxCorpusFrames; ++i) thinned.push_back(keep[static_cast<size_t>(i * step)]);
    keep = std::move(thinned);
  }
  return keep;
}

// Step 3: the AAM (thesis 3.1.1) on the kept samples; model.corpusSeq receives their frames.
AamModel buildCorpusAam(const std::vector<CalibrationSample>& samples,
                        const std::vector<size_t>& keep, const SampleShapes& shapes,
                        const CalibrationOptions& options, PersonModel& model) {
  std::vector<AamSample> aamSamples;
  aamSamples.reserve(keep.size());
  for (size_t i : keep) {
    AamSample a{samples[i].image, samples[i].landmarksPx, {}};
    if (shapes.shape3d) {
      // Texture under the 3D model's projection (where the fitter will sample it); shape: the
      // frontal projection of the fitted 3D shape (no pose).
      a.landmarksPx = shapes.shape3d->projectLandmarks(shapes.states[i]);
      a.shape = shapes.shape3d->frontal(shapes.states[i].params);
    }
    aamSamples.push_back(std::move(a));
    model.corpusSeq.push_back(samples[i].seq);
  }
  return buildAam(aamSamples, options.aam);
}

// Step 4: the corpus of appearance vectors c. 2.5D: the second pass, the AAM fitter on every
// corpus frame from its landmarks' state (states and poses are updated to the fitter's), which
// also sets the quality gate; else the AAM projection of the raw landmarks.
void fillCorpus(const std::vector<CalibrationSample>& samples, const std::vector<size_t>& keep,
                const AamModel& aam, SampleShapes& shapes, const CalibrationOptions& options,
                PersonModel& model, CalibrationStats& stats) {
  const int n = static_cast<int>(keep.size());
  model.corpus.resize(aam.numAppearanceModes(), n);
  if (!shapes.shape3d) {
    for (int c = 0; c < n; ++c)
      model.corpus.col(c) = aam.project(samples[keep[c]].image, samples[keep[c]].landmarksPx);
    return;
  }
  const auto tf = Clock::now();
  const ShapeModel3D& shape3d = *shapes.shape3d;
  const AamFitter fitter(aam.data(), shape3d, options.fitter);
  AamFitScratch scratch;
  AamFitResult fit;
  std::vector<float> residuals(n);
  for (int c = 0; c < n; ++c) {
    const size_t i = keep[c];
    fitter.fit(samples[i].image, shapes.states[i], scratch, fit);
    if (std::isfinite(fit.residual)) shapes.states[i] = fit.state;
    residuals[c] = fit.residual;
    model.corpus.col(c) = poseFreeAppearance(aam, shape3d, shapes.states[i].params, fit.textureParams);
    const HeadPose p = shapes.states[i].pose();
    shapes.poses[i] = {p.yawDeg, p.pitchDeg};
  }
  stats.fitSeconds = secondsSince(tf);
  stats.fitResidualMedian = model.fitResidualMedian = median(residuals);
  stats.fitGate = model.fitGate =
      std::max(options.minGate, options.gateFactor * quantile(residuals, 0.99f));
  model.shape3d = shape3d.data();
  model.poseFree = true;
}

// Step 5 (removePoseComponent): the least-squares linear map from the head pose (yaw, pitch) to
// the appearance vector, over the corpus, then removed: what is left of c does not vary with the
// pose linearly, so head turns do not become dominant directions.
void removePoseComponent(const std::vector<Eigen::Vector2f>& poses, const std::vector<size_t>& keep,
                         PersonModel& model) {
  const int n = static_cast<int>(keep.size());
  Eigen::MatrixXf pose(2, n);
  for (int c = 0; c < n; ++c) pose.col(c) = poses[keep[c]];
  model.poseMean = pose.rowwise().mean();
  pose.colwise() -= model.poseMean;
  const Eigen::MatrixXf centred = model.corpus.colwise() - model.corpus.rowwise().mean();
  Eigen::Matrix2f gram = pose * pose.transpose();
  gram.diagonal().array() += 1e-3f * n;  // degenerate when the head never moves
  model.poseToAppearance = centred * pose.transpose() * gram.inverse();
  model.corpus -= model.poseToAppearance * pose;
}

// Step 6: from the corpus, the neutral and dominant directions (3.2.2.1), the 2D simplex fan
// (3.2.2), the projection-error study for dims 1..8 (Figure 3.12), the reduced database (4.1.1),
// the TPS control map (4.3.2) and suggested labels.
core::Result<void> buildReading(const AamModel& aam, const std::string& name,
                                const CalibrationOptions& options, PersonModel& model) {
  const int n = static_cast<int>(model.corpusSeq.size());
  DominantDirectionOptions directionOptions = options.directions;
  if (options.neutralFrame >= 0) {
    int best = 0;
    for (int i = 1; i < n; ++i)
      if (std::llabs(model.corpusSeq[i] - options.neutralFrame) <
          std::llabs(model.corpusSeq[best] - options.neutralFrame))
        best = i;
    directionOptions.neutralIndex = best;
    if (model.corpusSeq[best] != options.neutralFrame)
      spdlog::info("calibrate: frame {} is not in the corpus; neutral = frame {}",
                   options.neutralFrame, model.corpusSeq[best]);
  }
  auto dirs = findDominantDirections(model.corpus, directionOptions);
  if (!dirs) return core::fail(name + ": " + dirs.error().message);
  model.directions = std::move(*dirs);
  auto fan = buildSimplexFan(model.directions, 2);
  if (!fan) return core::fail(name + ": " + fan.error().message);
  model.manifold = std::move(*fan);
  model.dimensionality =
      dimensionalityStudy(model.corpus, model.directions,
                          std::min(options.maxManifoldDimension, aam.numAppearanceModes()));
  model.reducedDatabase = selectReducedDatabase(model.corpus, model.directions.neutralIndex,
                                                options.reducedDatabaseSize);
  model.controlMap = fitControlMap(model.manifold, options.controlMapLambda).data();
  for (const ExpressionLabel& l : labelDirections(aam, model.directions))
    model.labels.push_back(l.label);
  return {};
}

}  // namespace

core::Result<PersonModel> buildPersonModel(std::vector<CalibrationSample> samples,
                                           const std::string& name,
                                           const CalibrationOptions& options,
                                           CalibrationStats* statsOut) {
  CalibrationStats local;
  CalibrationStats& stats = statsOut ? *statsOut : local;
  const auto t1 = Clock::now();
  const bool showProgress = options.progress && isatty(STDERR_FILENO);
  const int minFrames = std::max(options.directions.hullDims + 2, 10);
  auto tooFew = [&](size_t n) {
    return core::fail(name + ": only " + std::to_string(n) + " usable frames (need at least " +
                      std::to_string(minFrames) + ")");
  };
  if (static_cast<int>(samples.size()) < minFrames) return tooFew(samples.size());

  auto shapes = fitSampleShapes(samples, name, options, stats);
  stats.shapeSeconds = secondsSince(t1);
  if (!shapes) return std::unexpected(shapes.error());
  const std::vector<size_t> keep = selectCorpus(shapes->poses, options, stats);
  if (static_cast<int>(keep.size()) < minFrames) return tooFew(keep.size());

  if (showProgress)
    spdlog::info("calibrate: building the model from {} frames", keep.size());
  PersonModel model;
  model.sourceVideo = name;
  model.framesRead = stats.framesRead;
  const auto ta = Clock::now();
  const AamModel aam = buildCorpusAam(samples, keep, *shapes, options, model);
  stats.aamSeconds = secondsSince(ta);
  fillCorpus(samples, keep, aam, *shapes, options, model, stats);
  if (options.removePoseComponent) removePoseComponent(shapes->poses, keep, model);
  const auto tr = Clock::now();
  if (auto reading = buildReading(aam, name, options, model); !reading)
    return std::unexpected(reading.error());
  stats.readingSeconds = secondsSince(tr);
  model.aam = aam.data();

  stats.corpusSize = static_cast<int>(keep.size());
  stats.modelSeconds = secondsSince(t1);
  return model;
}

namespace {

// Both calibratePerson overloads: collect the samples from `input` (a source, or a way to open
// one per segment), then build the model.
template <typename Input>
core::Result<PersonModel> calibrateFrom(Input& input, const std::string& name,
                                        const core::TrackerConfig& config,
                                        const CalibrationOptions& options,
                                        CalibrationStats* statsOut) {
  CalibrationStats local;
  CalibrationStats& stats = statsOut ? *statsOut : local;
  stats = {};
  auto samples = collectCalibrationSamples(input, config, options, &stats);
  if (!samples) return std::unexpected(samples.error());
  return buildPersonModel(std::move(*samples), name, options, &stats);
}

}  // namespace

core::Result<PersonModel> calibratePerson(capture::FrameSource& source, const std::string& name,
                                          const core::TrackerConfig& config,
                                          const CalibrationOptions& options,
                                          CalibrationStats* statsOut) {
  return calibrateFrom(source, name, config, options, statsOut);
}

core::Result<PersonModel> calibratePerson(const OpenFrameSource& open, const std::string& name,
                                          const core::TrackerConfig& config,
                                          const CalibrationOptions& options,
                                          CalibrationStats* statsOut) {
  return calibrateFrom(open, name, config, options, statsOut);
}

}  // namespace mimic::analysis
