// What `mimic calibrate` does once its options are parsed (issue 3): from a recording of one
// person's face to their person model, in five steps:
//  1. load the motion dynamics to adapt (before the long tracking pass, so that a --dynamics
//     file that cannot be adapted fails at once);
//  2. track every frame of the video (in contiguous segments, one thread and decoder each:
//     CalibrationOptions::trackingThreads) and build the model (analysis/person_model/calibration.h),
//     keeping the landmark track for step 3;
//  3. adapt the dynamics to the person's amplitude scales measured on that track (thesis ch. 5;
//     avatar/learning/person_adaptation.h) and store them in the model;
//  4. name the directions: the EMFACS emotion of the default head's pose at each direction,
//     else the landmark geometry's suggestion (issue 11 item 6);
//  5. write the model, and the report when asked.
// cmd_calibrate.cpp only registers the CLI options and calls runCalibration().
//
// Output: progress and results as "calibrate: ..." lines on stderr:
//   "calibrate: <n> frames read, <n> tracked, <n> too small, <n> turned; corpus <n>; tracking
//    <s> s, model <s> s", "calibrate: model stages: 3D shapes <s> s, AAM <s> s, corpus fit <s> s,
//    reading <s> s", the 2.5D AAM's modes and residuals, the dynamics adapted ("calibrate:
//    motion dynamics adapted from <base>: ..."), one line per direction ("calibrate: d<k>
//    <label> (EMFACS: <emotion> <score>; landmarks: <label>)"). Steps 3 and 4 degrade to a
//   "calibrate: warning: ..." line instead of failing: the model is usable without them.
// Errors (returned, nothing printed): an unusable --dynamics file (loadAdaptableDynamics), the
// video's (VideoFileSource::open, next()), calibratePerson's, savePersonModel's and
// writeCalibrationReport's.
#pragma once

#include <string>

#include "analysis/person_model/calibration.h"
#include "analysis/person_model/person_model.h"
#include "core/config.h"
#include "core/error.h"

namespace mimic::app {

struct CalibrateOptions {
  std::string video;        // recording of the person's face
  std::string out;          // person model file to write
  std::string report;       // directory for the calibration report; empty: none
  std::string dynamics;     // motion dynamics to adapt; empty: the shipped defaults
  bool noDynamics = false;  // store no motion dynamics (the avatar uses the shipped ones)
  // Corpus size, pose limits, neutral frame, frames read, 2.5D or 2D model. Its onObservation
  // is the workflow's own (it keeps the landmark track) and must be left empty.
  analysis::CalibrationOptions calibration;
};

struct CalibrateResult {
  analysis::PersonModel model;  // as written to CalibrateOptions::out
  analysis::CalibrationStats stats;
  bool dynamicsStored = false;  // false after a "no motion dynamics stored" warning, or none asked
};

core::Result<CalibrateResult> runCalibration(const CalibrateOptions& options,
                                             const core::TrackerConfig& tracker);

}  // namespace mimic::app
