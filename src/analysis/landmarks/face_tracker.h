// Per-frame 68-point face landmark tracker: dlib's HOG face detector finds the face, dlib's
// ensemble-of-regression-trees shape predictor (Kazemi & Sullivan, CVPR 2014) places the 68
// iBUG points, and between detections the face box is carried over from the previous frame's
// landmarks.
//
// Design goal: the landmarks match what "dlib run directly on every frame" (detector box +
// predictor, as in dlib's face_landmark_detection_ex) would give, at a fraction of the cost.
// The predictor's result depends on the box it is run on, so at each detection the tracker
// records how the detector's box sits relative to the landmarks it produced (centre offset
// and size in units of the landmarks' own centroid/scale, a similarity relation). While
// tracking, that relation applied to the previous frame's landmarks gives a detector-like
// box for the current frame, and only the predictor runs (no detector, no grey conversion).
//
// The track is validated by re-running the detector in a small region around the face every
// `redetectInterval` frames, and immediately when the carried-over box fails a sanity check
// (its size differs by more than 30% from the previous frame's or the last detection's, it
// moves by more than half its size, or more than 10% of it is outside the image). No face
// in that region means the face is lost: that frame reports kLost and the next frame runs a
// full-frame detection. A face that vanishes without tripping a check (say, covered by a
// hand) is still reported, on the predictor's guess, until the next validation, i.e. for
// at most redetectInterval - 1 frames.
//
// Among several faces, a full-frame detection prefers the one nearest to where the face was
// last seen (if it was seen within the last 30 frames); with no such history it takes the
// largest. Faces smaller than `minFacePx` are ignored.
//
// Full-frame detection runs on a grey copy downscaled to at most `detectMaxSidePx` on its
// long side. dlib's detector window is 80x80 px, so frames smaller than that budget that
// show no face are tried once more upsampled to the budget (at most 2x), which finds faces
// down to ~40 px in e.g. 360x288 video at no more than one budget-sized detection's cost.
//
// Thread safety: none. A FaceTracker holds per-track state and scratch images; use one per
// analysis thread. Distinct instances are independent.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>

#include "analysis/landmarks/shape68.h"
#include "analysis/landmarks/face_observation.h"
#include "core/config.h"
#include "core/error.h"

namespace mimic::analysis {

class FaceTracker {
 public:
  // Loads the detector (built into dlib) and the shape predictor from config.landmarkModel.
  // Requires: config values within the ranges core::loadConfig() enforces.
  // Errors: "<path>: landmark model not found (install Debian package libdlib-data)",
  //         "<path>: cannot read landmark model: <reason>" (unreadable, truncated, corrupt,
  //         or not a 68-point model).
  static core::Result<std::unique_ptr<FaceTracker>> create(const core::TrackerConfig& config);

  // A new tracker with this one's config, detector and shape predictor (copied, so that the
  // model file is not read again) and no track: as create() would give, for another thread.
  std::unique_ptr<FaceTracker> clone() const;

  ~FaceTracker();
  FaceTracker(const FaceTracker&) = delete;
  FaceTracker& operator=(const FaceTracker&) = delete;

  // Landmarks for one frame of a sequence (frames in order; seq/timestampUs are copied into
  // the result). Requires: bgr non-empty, CV_8UC3. `bgr` is read, never copied or kept.
  // Guarantees: status kOk with 68 landmarks (image pixels, 0-based: the centre of the
  // top-left pixel is (0,0)) and faceBoxPx = the box the predictor ran on, as (left, top,
  // width, height) of dlib's inclusive pixel rectangle; or kLost. detectorRan /
  // facesDetected report whether the detector ran on this frame and how many faces (of at
  // least minFacePx) it saw, full-frame or in the validation region.
  FaceObservation track(const cv::Mat& bgr, int64_t seq, int64_t timestampUs);

  // Forgets the track and the last face position: the next frame runs a full-frame
  // detection and, among several faces, takes the largest.
  void reset();

  // Continues the track from landmarks found by another tracker (the AAM fitter): the next
  // track() runs the predictor in the box these landmarks give (with the relation of the last
  // detection) instead of where this tracker last was. No-op before the first detection.
  void follow(const Shape68& landmarksPx);

  // Runs the detector in a region around `landmarksPx` (as track()'s periodic validation does)
  // and returns how many faces of at least minFacePx it found there, and whether one of them
  // lies where the landmarks are (within half a face box). Costs one small detection.
  struct Nearby {
    int faces = 0;
    bool match = false;
  };
  Nearby detectNear(const cv::Mat& bgr, const Shape68& landmarksPx);

  // True when the next track() will carry the face over rather than search the whole frame.
  bool isTracking() const;

 private:
  struct Impl;
  explicit FaceTracker(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::analysis
