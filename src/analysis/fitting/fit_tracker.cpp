#include "analysis/fitting/fit_tracker.h"

#include <array>
#include <cmath>

#include "analysis/fitting/face_template_3d.h"

namespace mimic::analysis {

const char* toString(FitStatus status) {
  switch (status) {
    case FitStatus::kOk: return "ok";
    case FitStatus::kLost: return "lost";
    case FitStatus::kNotConverged: return "not_converged";
  }
  return "?";
}

const char* toString(FitSource source) { return source == FitSource::kAam ? "aam" : "dlib"; }

core::Result<std::unique_ptr<FitTracker>> FitTracker::create(
    const core::TrackerConfig& config, std::shared_ptr<const PersonModel> person,
    const FitTrackerOptions& options) {
  if (options.useAam && person && !person->hasShapeModel())
    return core::fail(person->sourceVideo +
                      ": person model has no 2.5D shape model (calibrated by an older mimic or "
                      "with --tracker dlib): calibrate again to track with the AAM");
  auto dlib = FaceTracker::create(config);
  if (!dlib) return std::unexpected(dlib.error());
  return std::unique_ptr<FitTracker>(new FitTracker(std::move(*dlib), std::move(person), options));
}

FitTracker::FitTracker(std::unique_ptr<FaceTracker> dlib, std::shared_ptr<const PersonModel> person,
                       const FitTrackerOptions& options)
    : dlib_(std::move(dlib)),
      person_(std::move(person)),
      options_(options),
      landmarkFilter_(2 * kNumLandmarks, options.landmarkFilter),
      poseFilter_(3, options.poseFilter) {
  if (person_) aam_.emplace(person_->aam);
  if (person_ && person_->hasShapeModel()) {
    shape_.emplace(person_->shape3d);
    // Built in dlib mode too: it samples the texture under a 3D fit of dlib's points.
    fitter_.emplace(person_->aam, *shape_, options_.fitter);
    gate_ = person_->fitGate * options_.gateScale;
  } else {
    shape_.emplace(genericRigidModel());
  }
  if (!options_.useAam) useAam_ = false;
  else useAam_ = fitter_.has_value();
}

void FitTracker::reset() {
  dlib_->reset();
  haveState_ = false;
  landmarkFilter_.reset();
  poseFilter_.reset();
  lastTimestampUs_ = -1;
}

bool FitTracker::fitFrom(const cv::Mat& bgr, const ShapeState& start) {
  fitter_->fit(bgr, start, scratch_, result_);
  return std::isfinite(result_.residual) && result_.residual <= gate_ && result_.state.scale > 1.f;
}

void FitTracker::accept(FaceFit& fit) {
  state_ = result_.state;
  haveState_ = true;
  fit.status = FitStatus::kOk;
  fit.landmarksPx = toShape68(result_.landmarksPx);
  lastGood_ = fit.landmarksPx;
  fit.headPose = state_.pose();
  fit.residual = result_.residual;
  fit.iterations = result_.iterations;
  if (aam_ && person_->poseFree) {
    fit.appearance = poseFreeAppearance(*aam_, *shape_, state_.params, result_.textureParams);
    removePoseComponent(fit);
  }
}

void FitTracker::removePoseComponent(FaceFit& fit) const {
  // Models calibrated with --remove-pose: the corpus lost its linear pose component (pose of
  // the 3D fit, as here), so every reading loses it too.
  if (person_->poseToAppearance.size() == 0) return;
  const Eigen::Vector2f pose(fit.headPose.yawDeg, fit.headPose.pitchDeg);
  fit.appearance -= person_->poseToAppearance * (pose - person_->poseMean);
}

void FitTracker::appearanceFromLandmarks(const cv::Mat& bgr, FaceFit& fit, const ShapeState& state) {
  if (!aam_) return;
  if (person_->poseFree && fitter_) {
    Eigen::VectorXf bt;
    fitter_->residualAt(bgr, state, scratch_, &bt);
    fit.appearance = poseFreeAppearance(*aam_, *shape_, state.params, bt);
    removePoseComponent(fit);
    return;
  }
  fit.appearance = aam_->project(bgr, fit.landmarksPx);
  if (person_->poseToAppearance.size() != 0) {
    const Eigen::Vector2f pose = legacyYawPitch(fit.landmarksPx);
    fit.appearance -= person_->poseToAppearance * (pose - person_->poseMean);
  }
}

FaceFit FitTracker::fromDlib(const FaceObservation& obs, const cv::Mat& bgr) {
  FaceFit fit;
  fit.seq = obs.seq;
  fit.timestampUs = obs.timestampUs;
  fit.source = FitSource::kDlib;
  fit.detectorRan = obs.detectorRan;
  fit.facesDetected = obs.facesDetected;
  if (obs.status != TrackStatus::kOk) return fit;
  fit.status = FitStatus::kOk;
  fit.landmarksPx = obs.landmarksPx;
  const ShapeState state = shape_->fitLandmarks(toShapeVector(obs.landmarksPx), shapeScratch_);
  fit.headPose = state.pose();
  appearanceFromLandmarks(bgr, fit, state);
  return fit;
}

FaceFit FitTracker::track(const cv::Mat& bgr, int64_t seq, int64_t timestampUs) {
  if (!useAam_) {
    FaceFit fit = fromDlib(dlib_->track(bgr, seq, timestampUs), bgr);
    finish(fit);
    return fit;
  }
  FaceFit fit;
  fit.seq = seq;
  fit.timestampUs = timestampUs;
  fit.source = FitSource::kAam;
  if (haveState_) {
    bool ok = fitFrom(bgr, state_);
    if (ok && options_.validateInterval > 0 && ++framesSinceValidation_ >= options_.validateInterval) {
      framesSinceValidation_ = 0;
      const FaceTracker::Nearby near = dlib_->detectNear(bgr, toShape68(result_.landmarksPx));
      fit.detectorRan = true;
      fit.facesDetected = near.faces;
      ok = near.match;
    }
    if (ok) {
      accept(fit);
      finish(fit);
      return fit;
    }
    // Re-initialise: when the detector still sees the face about where it last was, dlib's
    // predictor starts from there (local, cheap); otherwise dlib searches the whole frame, so a
    // frame with no face is reported lost rather than a predictor run on nothing.
    if (!fit.detectorRan) {
      const FaceTracker::Nearby near = dlib_->detectNear(bgr, lastGood_);
      fit.detectorRan = true;
      fit.facesDetected = near.faces;
      if (near.match) dlib_->follow(lastGood_);
      else dlib_->reset();
    } else {
      dlib_->reset();
    }
  }
  const FaceObservation obs = dlib_->track(bgr, seq, timestampUs);
  fit.detectorRan = fit.detectorRan || obs.detectorRan;
  fit.facesDetected = std::max(fit.facesDetected, obs.facesDetected);
  haveState_ = false;
  if (obs.status != TrackStatus::kOk) {
    finish(fit);
    return fit;
  }
  const ShapeState start = shape_->fitLandmarks(toShapeVector(obs.landmarksPx), shapeScratch_);
  if (fitFrom(bgr, start)) {
    framesSinceValidation_ = 0;
    accept(fit);
  } else {
    fit.status = FitStatus::kNotConverged;
    fit.landmarksPx = obs.landmarksPx;
    fit.residual = result_.residual;
    fit.iterations = result_.iterations;
  }
  finish(fit);
  return fit;
}

void FitTracker::finish(FaceFit& fit) {
  if (!options_.smoothing) return;
  if (!fit.ok()) {
    landmarkFilter_.reset();
    poseFilter_.reset();
    lastTimestampUs_ = -1;
    return;
  }
  const double dt = lastTimestampUs_ >= 0 ? (fit.timestampUs - lastTimestampUs_) / 1e6 : 0.0;
  lastTimestampUs_ = fit.timestampUs;
  // The filter runs in float on the interleaved points, as it always has (on the stack: track()
  // allocates nothing here).
  std::array<float, 2 * kNumLandmarks> points;
  for (int i = 0; i < kNumLandmarks; ++i) {
    const cv::Point2f p = toPoint2f(fit.landmarksPx[i]);
    points[2 * i] = p.x;
    points[2 * i + 1] = p.y;
  }
  landmarkFilter_.apply(points.data(), dt);
  for (int i = 0; i < kNumLandmarks; ++i)
    fit.landmarksPx[i] = toVector2d({points[2 * i], points[2 * i + 1]});
  float angles[3] = {fit.headPose.yawDeg, fit.headPose.pitchDeg, fit.headPose.rollDeg};
  poseFilter_.apply(angles, dt);
  fit.headPose.yawDeg = angles[0];
  fit.headPose.pitchDeg = angles[1];
  fit.headPose.rollDeg = angles[2];
}

}  // namespace mimic::analysis
