// The per-frame face tracker of the pipeline: frame -> FaceFit (issue 10's tracking policy).
//
// With a person model that has a 2.5D shape model (and unless dlib is forced), the 2.5D AAM
// fitter tracks the face frame to frame, warm-started from the previous frame's state; dlib
// (FaceTracker) only bootstraps and re-initialises:
//   - no state (first frame, after a loss): dlib detects the face and places 68 points, the 3D
//     shape model is fitted to them, and the AAM fit starts from there;
//   - quality gate: a fit whose texture residual exceeds the person model's fitGate is not
//     accepted; the detector looks around the last good landmarks and, when it sees the face
//     there, dlib's predictor runs from them (a cheap, local re-initialisation), else dlib
//     searches the whole frame; the AAM is fitted again from dlib's points; if that fails, the frame
//     is kNotConverged (a face the model does not explain: a hand over the mouth, a turn beyond
//     the calibration) or kLost (the detector sees no face), and the next frame starts afresh;
//   - every `validateInterval` frames the detector checks that a face is where the fit is, so a
//     fit can never stay locked on something else;
//   - optional One Euro smoothing of the output landmarks and pose (off by default: on the
//     shared recordings it lowered the jitter of the AAM output less than it added lag; see
//     the README's tracker figures).
// Without a 2.5D shape model, or with `useAam = false`, every frame is dlib's (FaceTracker), with
// the head pose from the person's 3D model when there is one, else from the generic template.
// The appearance vector c (with a person model) is pose-free when the model is (poseFree): from
// the fitted 3D shape's frontal projection and the texture sampled under it; for older models,
// the AAM projection of the 2D landmarks minus the model's pose component, as calibration made
// their corpus.
//
// Thread safety: none; one per analysis thread. track() allocates only the FaceFit's appearance
// vector (and inside dlib on re-initialisation).
#pragma once

#include <memory>
#include <optional>
#include <opencv2/core/mat.hpp>

#include "analysis/landmarks/face_tracker.h"
#include "analysis/fitting/aam_fitter.h"
#include "analysis/fitting/face_fit.h"
#include "analysis/fitting/one_euro_filter.h"
#include "analysis/person_model/person_model.h"
#include "core/config.h"
#include "core/error.h"

namespace mimic::analysis {

struct FitTrackerOptions {
  bool useAam = true;          // false: dlib on every frame (--tracker dlib)
  bool smoothing = false;      // One Euro on landmarks and pose
  // Landmark px. Measured (mimic eval-tracker, README): 2 Hz / 0.2 lags 0.3-0.7 frames where
  // 1 Hz / 0.02 lagged about one frame, for a little less jitter reduction.
  OneEuroParams landmarkFilter{2.0f, 0.2f, 1.0f};
  OneEuroParams poseFilter{1.0f, 0.02f, 1.0f};      // degrees
  int validateInterval = 30;   // frames between detector checks of an AAM track (0: never)
  float gateScale = 1.0f;      // multiplies the person model's fitGate
  AamFitterOptions fitter;
};

class FitTracker {
 public:
  // person may be null (dlib only, generic pose, no appearance). Errors: FaceTracker's, and
  // "<source video>: person model has no 2.5D shape model (calibrated by an older mimic or with
  // --tracker dlib): calibrate again to track with the AAM" when useAam is set and the model
  // cannot fit.
  static core::Result<std::unique_ptr<FitTracker>> create(
      const core::TrackerConfig& config, std::shared_ptr<const PersonModel> person,
      const FitTrackerOptions& options = {});

  FaceFit track(const cv::Mat& bgr, int64_t seq, int64_t timestampUs);
  void reset();
  FitSource source() const { return useAam_ ? FitSource::kAam : FitSource::kDlib; }
  const AamFitter* fitter() const { return fitter_ ? &*fitter_ : nullptr; }
  const AamFitResult& lastFit() const { return result_; }

 private:
  FitTracker(std::unique_ptr<FaceTracker> dlib, std::shared_ptr<const PersonModel> person,
             const FitTrackerOptions& options);
  FaceFit fromDlib(const FaceObservation& obs, const cv::Mat& bgr);
  bool fitFrom(const cv::Mat& bgr, const ShapeState& start);
  void accept(FaceFit& fit);
  void finish(FaceFit& fit);
  void appearanceFromLandmarks(const cv::Mat& bgr, FaceFit& fit, const ShapeState& state);
  void removePoseComponent(FaceFit& fit) const;

  std::unique_ptr<FaceTracker> dlib_;
  std::shared_ptr<const PersonModel> person_;
  FitTrackerOptions options_;
  std::optional<AamModel> aam_;
  std::optional<ShapeModel3D> shape_;  // the person's, else the generic template
  std::optional<AamFitter> fitter_;
  float gate_ = 0;
  AamFitScratch scratch_;
  AamFitResult result_;
  ShapeFitScratch shapeScratch_;
  bool useAam_ = false;
  bool haveState_ = false;
  ShapeState state_;
  Shape68 lastGood_ = zeroShape68();
  int framesSinceValidation_ = 0;
  OneEuroFilter landmarkFilter_, poseFilter_;
  int64_t lastTimestampUs_ = -1;
};

}  // namespace mimic::analysis
