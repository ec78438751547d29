// Person calibration: from frames of one person's face to a PersonModel (issues 3 and 10).
//
// Two steps, so that calibration takes frames or observations and opens no file itself:
//  1. collectCalibrationSamples: reads a FrameSource, tracks every frame with dlib
//     (FaceTracker), keeps frames whose track is ok and whose face box is at least
//     `minFaceBoxPx`, and of those every `frameStride`-th, as grey crops with their landmarks.
//     Callers with landmarks of their own (rendered faces, annotated stills) skip this step.
//     Given a way to open the recording again (OpenFrameSource), the frames are split into
//     `trackingThreads` contiguous segments tracked at once, each by its own source and
//     FaceTracker, and joined in order (see collectCalibrationSamples below).
//  2. buildPersonModel, from the samples (one function of calibration.cpp per step below):
//     - the 2.5D shape model (thesis 6.2, poseFree = true, the default): the person's 3D shape
//       model by non-rigid structure from motion on the samples' landmarks (nonrigid_sfm.h),
//       every sample's head pose and 3D shape fitted to its landmarks;
//     - samples turned away from the usual pose are dropped (pose relative to the median of the
//       samples, so the template's bias cancels);
//     - the AAM (thesis 3.1.1): shape PCA on the frontal projections of the fitted 3D shapes
//       (pose removed), textures sampled under the fitted 3D shapes' projections, combined PCA;
//     - second pass: every sample fitted by the 2.5D AAM fitter (aam_fitter.h) from its
//       landmarks' state; its pose-free appearance vector c goes into the corpus, its residual
//       sets the fitter's quality gate;
//     - then the neutral and dominant directions (3.2.2.1), the 2D simplex fan (3.2.2), the
//       projection-error study for dims 1..8 (Figure 3.12), the reduced database (4.1.1), the
//       TPS control map (4.3.2) and suggested labels.
//     With poseFree = false (`--tracker dlib`), the model is built as before issue 10: the AAM
//     on the raw 2D landmarks, c their projection, no 3D shape model (the fitter cannot track).
//
// Not thread-safe across calls sharing a callback; otherwise re-entrant.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "analysis/landmarks/face_observation.h"
#include "analysis/fitting/aam_fitter.h"
#include "analysis/fitting/nonrigid_sfm.h"
#include "analysis/person_model/person_model.h"
#include "capture/frame_source.h"
#include "core/config.h"
#include "core/error.h"

namespace mimic::analysis {

struct CalibrationOptions {
  int minFaceBoxPx = 60;         // smaller faces give too little texture
  float maxYawDeg = 20.f;        // drop frames turned further than this
  float maxPitchDeg = 15.f;
  // Thresholds apply to the pose minus the median pose of the samples (the person's usual pose
  // towards this camera): a generic template biases absolute angles by several degrees, while
  // the AAM only needs the pose to stay near one view. false: absolute angles.
  bool poseRelativeToMedian = true;
  int frameStride = 0;           // keep every k-th usable frame; 0: automatic
  int maxCorpusFrames = 1500;    // automatic stride keeps about this many (speed)
  int64_t maxFramesRead = -1;    // read only the first frames of the video (-1: all)
  int maxManifoldDimension = 8;  // dimensionality study 1..this
  int reducedDatabaseSize = 35;
  float controlMapLambda = 0.f;  // TPS smoothing (0: interpolating)
  // The neutral expression: source-video frame index (the corpus frame closest to it is used),
  // or -1 for the automatic choice. For recordings without a resting face, where the
  // automatic neutral lands on an expression (labels are measured from the neutral).
  int64_t neutralFrame = -1;
  // Remove the part of the appearance vectors that varies linearly with the head pose
  // (PersonModel::poseToAppearance). Off by default; with the pose-free 2.5D model it is rarely
  // useful (the fitter's appearance carries no pose), and when the person's pose goes with the
  // expression it removes the expression too.
  bool removePoseComponent = false;
  // The 2.5D AAM (issue 10). false: the pre-issue-10 2D model (no 3D shape, no fitter).
  bool poseFree = true;
  NonRigidSfmOptions sfm;
  AamFitterOptions fitter;
  // The fitter's quality gate: gateFactor times the 99th percentile of the corpus residuals, at
  // least minGate. Measured (lp_d18 and franck, trained on their first 60 %): the person's
  // face fits at 0.03-0.15, expressions the calibration never saw (lp_d18's laugh) at up to
  // 0.3, while a fit half an eye distance off the face, or on noise, leaves 0.88-0.98. The
  // corpus alone would give too tight a gate for new expressions.
  float gateFactor = 2.0f;
  float minGate = 0.4f;
  AamOptions aam;
  DominantDirectionOptions directions;
  bool progress = true;          // the notes below and onTrackingProgress
  // Segments tracked at once by collectCalibrationSamples(OpenFrameSource): 0 for one per core
  // (at most 4); 1 tracks serially. Videos of fewer than kMinSegmentFrames per segment, or of
  // unknown length, use fewer. Serial by default: a later segment's decoder reads and converts
  // every frame before it to skip them, which cost more than the second core gave on franck.webm
  // on a loaded 2-core machine (README, calibration time).
  int trackingThreads = 1;
  // Called about every 0.25 s while the video is tracked, and once at the end (finished), with
  // the frames read, the frames expected (-1 when unknown) and the seconds since tracking began:
  // `mimic calibrate` draws its terminal meter from it (app/calibrate_workflow.cpp).
  std::function<void(int64_t done, int64_t total, double seconds, bool finished)>
      onTrackingProgress;
  // Called with every frame's tracking result, in order (lost frames too): lets the caller keep
  // the landmark track (calibrate adapts the motion dynamics to it) without a second pass.
  std::function<void(const FaceObservation&)> onObservation;
};

// One calibration frame: an image (BGR or grey, typically a crop around the face) and the 68
// landmarks of the face in it.
struct CalibrationSample {
  int64_t seq = 0;  // source frame index
  cv::Mat image;
  Shape68 landmarksPx = zeroShape68();
};

// framesTurned counts samples outside the pose thresholds.
struct CalibrationStats {
  int framesRead = 0, framesTracked = 0, framesSmall = 0, framesTurned = 0, corpusSize = 0;
  double trackSeconds = 0, modelSeconds = 0;
  // Step 1's segments, and the seams where the next segment's track became the serial one
  // within the overlap (collectCalibrationSamples(OpenFrameSource)).
  int trackingSegments = 1, seamsRejoined = 0;
  // The 2.5D model: 3D modes, median reprojection error of the 3D model on the samples' landmarks
  // (px), the corpus fit residuals (median) and the gate set from them.
  int shapeModes3d = 0;
  float sfmRmsPx = 0, fitResidualMedian = 0, fitGate = 0;
  double fitSeconds = 0;
  // The model's stages (modelSeconds in all): the 3D shape model and the samples' fits, the AAM,
  // and the reading (directions, fan, dimensionality study, reduced database, control map).
  double shapeSeconds = 0, aamSeconds = 0, readingSeconds = 0;
};

// Step 1. Errors: the source's and the tracker's.
core::Result<std::vector<CalibrationSample>> collectCalibrationSamples(
    capture::FrameSource& source, const core::TrackerConfig& config,
    const CalibrationOptions& options, CalibrationStats* stats = nullptr);

// Opens the recording afresh at its first frame (each call a new, independent source).
using OpenFrameSource = std::function<core::Result<std::unique_ptr<capture::FrameSource>>()>;
// A shorter segment is not worth its thread: its start is decoded by the thread that skips to it.
inline constexpr int64_t kMinSegmentFrames = 250;

// Step 1 in parallel: the expected frames [0, n) split into contiguous segments (seams on
// multiples of redetectInterval, where the serial tracker validates its track), segment k
// tracked by a thread with its own source (which reads and drops the frames before the
// segment) and its own FaceTracker (a clone: one model read); the last one runs to the end of
// the stream. The result, the stats and the onObservation calls (made in frame order after
// all segments are tracked) are the serial ones, except after a seam: there the new tracker
// starts with a full-frame detection where the serial one carried the face over, and later
// validations detect around boxes a few pixels apart, so its landmarks differ slightly (first
// 620 frames of franck.webm: mean point distance median 0.60 px, worst frame 1.31 px) to the
// segment's end. Each segment but the last tracks 60 frames into the next; the first frame
// there where both trackers ran the detector and agree exactly hands over (from it on the
// track is the serial one), else the next segment takes over at its start. The later segments'
// usable frames are kept as crops until the stride's phase is known (half of them with two
// threads).
// Errors: the earliest segment's (as serially: the source's and the tracker's).
core::Result<std::vector<CalibrationSample>> collectCalibrationSamples(
    const OpenFrameSource& open, const core::TrackerConfig& config,
    const CalibrationOptions& options, CalibrationStats* stats = nullptr);

// Step 2. `name` names the recording in errors and in the model. Errors: "<name>: only <n>
// usable frames (need at least <m>)", and the 3D model's and the manifold's ("<name>: <reason>").
core::Result<PersonModel> buildPersonModel(std::vector<CalibrationSample> samples,
                                           const std::string& name,
                                           const CalibrationOptions& options = {},
                                           CalibrationStats* stats = nullptr);

// Both steps on a frame source.
core::Result<PersonModel> calibratePerson(capture::FrameSource& source, const std::string& name,
                                          const core::TrackerConfig& config,
                                          const CalibrationOptions& options = {},
                                          CalibrationStats* stats = nullptr);
core::Result<PersonModel> calibratePerson(const OpenFrameSource& open, const std::string& name,
                                          const core::TrackerConfig& config,
                                          const CalibrationOptions& options = {},
                                          CalibrationStats* stats = nullptr);

}  // namespace mimic::analysis
