// Person calibration: from a video of one person's face to a PersonModel (issue 3).
//
// Steps: track every frame with FaceTracker; keep frames whose track is ok and whose face box
// is at least `minFaceBoxPx`; sample every `frameStride`-th of those; drop the sampled frames
// whose head is turned away from the usual pose (automatic: enough to stay within `maxCorpusFrames`); train the AAM on the kept
// frames (thesis 3.1.1), project them to appearance vectors c, then find the neutral and the
// dominant directions (3.2.2.1), build the 2D simplex fan (3.2.2), the projection-error study
// for dims 1..8 (Figure 3.12), the reduced database (4.1.1, 35 frames), the TPS control map
// (4.3.2) and suggested labels.
//
// Head pose: a generic 3D template of six landmarks (nose tip 30, chin 8, outer eye corners
// 36/45, mouth corners 48/54; the classic values in mm of the OpenCV head-pose tutorials) is
// fitted to the 2D landmarks by a scaled-orthographic (weak-perspective) camera: an affine
// least-squares fit, orthonormalised by SVD. The viewing direction in template coordinates
// gives yaw and pitch, independent of roll. Weak perspective is accurate to a few degrees for
// a face far from the camera compared with its depth (~10 cm), which is all a threshold needs.
// (cv::solvePnP would need opencv_calib3d, which the analysis library does not link.)
//
// Not thread-safe across calls sharing a callback; otherwise re-entrant (each call owns its
// tracker).
#pragma once

#include <functional>
#include <string>

#include "analysis/face_observation.h"
#include "analysis/person_model/person_model.h"
#include "core/config.h"
#include "core/error.h"

namespace mimic::analysis {

struct CalibrationOptions {
  int minFaceBoxPx = 60;         // smaller faces give too little texture
  float maxYawDeg = 20.f;        // drop frames turned further than this
  float maxPitchDeg = 15.f;
  // Thresholds apply to the pose minus the median pose of the sampled frames (the person's
  // usual pose towards this camera): the generic template biases absolute angles by several
  // degrees (on franck.webm the medians are yaw -13, pitch +11), while the AAM only needs
  // the pose to stay near one view. false: absolute angles.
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
  // (PersonModel::poseToAppearance) before finding the neutral and the directions. Off by
  // default: it helps when the pose varies independently of the expression (franck.webm: no
  // direction is a head turn any more, 5 directions instead of 7), but when the person's pose
  // goes with the expression (Pexels sad-to-joy: head down crying, up laughing) it removes the
  // expression too (sad and joyful frames stop separating on the disk). Measured in the notes
  // of issue 3; the pose threshold above is always applied.
  bool removePoseComponent = false;
  AamOptions aam;
  DominantDirectionOptions directions;
  bool progress = true;          // "\rcalibrate: n/N frames (ETA s)" to stderr when a tty
  // Called with every frame's tracking result, in order (lost frames too): lets the caller keep
  // the landmark track (calibrate adapts the motion dynamics to it) without a second pass.
  std::function<void(const FaceObservation&)> onObservation;
};

struct HeadPose {
  float yawDeg = 0, pitchDeg = 0;
};

// Weak-perspective yaw/pitch of a 68-point face (see above).
HeadPose estimateHeadPose(const Landmarks& landmarksPx);

// framesTurned counts sampled frames (every frameStride-th usable one) outside the thresholds.
struct CalibrationStats {
  int framesRead = 0, framesTracked = 0, framesSmall = 0, framesTurned = 0, corpusSize = 0;
  double trackSeconds = 0, modelSeconds = 0;
};

// Errors: the video source's errors, the tracker's, "<video>: only <n> usable frames (need at
// least <m>)", and the manifold's ("<video>: <reason>").
core::Result<PersonModel> calibratePerson(const std::string& videoPath,
                                          const core::TrackerConfig& config,
                                          const CalibrationOptions& options = {},
                                          CalibrationStats* stats = nullptr);

}  // namespace mimic::analysis
