// FaceFit: the per-frame result of face analysis, passed down the pipeline once (issue 10), so
// that nothing downstream recomputes the pose or the appearance.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core/types.hpp>

#include "analysis/aam/shape_alignment.h"
#include "analysis/fitting/head_pose.h"

namespace mimic::analysis {

enum class FitStatus {
  kOk,            // landmarks, pose (and appearance with a person model) are valid
  kLost,          // no face in view
  kNotConverged,  // a face is there, but the person model does not explain it (residual above
                  // the gate: occlusion, a turn beyond the model, another person); landmarks
                  // hold the detector's guess, nothing downstream should use them
};

enum class FitSource {
  kAam,   // the 2.5D AAM fitter (a person model is loaded)
  kDlib,  // dlib's shape predictor (no person model, or --tracker dlib)
};

const char* toString(FitStatus status);  // "ok", "lost", "not_converged"
const char* toString(FitSource source);  // "aam", "dlib"

struct FaceFit {
  int64_t seq = 0;
  int64_t timestampUs = 0;
  FitStatus status = FitStatus::kLost;
  FitSource source = FitSource::kDlib;
  Shape68 landmarksPx = zeroShape68();  // image pixels; valid unless lost
  HeadPose headPose;        // renderer convention (head_pose.h); valid when ok
  // Pose-free appearance vector c of the person model (N_a values), when a person model is
  // loaded and status is ok; empty otherwise.
  Eigen::VectorXf appearance;
  float residual = 0;       // AAM texture residual (aam source; 0 for dlib)
  int iterations = 0;       // fitter iterations (aam source)
  bool detectorRan = false; // the face detector ran on this frame
  int facesDetected = 0;    // faces it saw when it ran
  bool ok() const { return status == FitStatus::kOk; }
};

}  // namespace mimic::analysis
