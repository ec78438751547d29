// Held-out evaluation of the motion models (issue 4, thesis 5.2.2.1 / Figure 5.4).
//
// Train on some transitions, test on others, and for every held-out transition predict the
// recorded trajectory from the same start (rest at the start value with TrainOptions::restStart,
// else the recorded samples up to the command switch) with the recorded target, by:
//   hammerstein    the closed-loop Hammerstein model of that axis (simulated, noise off)
//   arx            the linear closed loop of the same orders (N(e) = e), fitted the same way
//   smoothstep     3t^2 - 2t^3 from start to target over the axis's median training duration
//   linear_interp  linear from start to target over the same duration
// plus hammerstein_ls / arx_ls: the same models without the simulation-error refinement. Every
// method starts at the same command switch (switchLead samples before the detected onset).
// Error of one transition: RMS over the samples after the switch of (prediction - recorded)
// / |amplitude|; a method's rms_error is the root of the mean of those squared errors over the
// test transitions (each transition weighs the same), median_error their median.
// Also reported, for reading the raw figure: rms_error_vs_smoothed (the same error against the
// zero-phase smoothed recording, i.e. mostly without tracker jitter); jitter_floor (the smoothed
// recording's own error against the raw one: what even a perfect predictor of the jitter-free
// motion would score); oracle_smoothstep (smoothstep with the duration fitted on each test
// transition itself: what knowing every transition's speed would give); and all of them per
// amplitude bin (|amplitude| / the axis's training amplitude scale), where amplitude-dependent
// dynamics show, overall and per fold; hammerstein_minus: paired mean difference of the squared
// per-transition errors against each other method, with its standard error.
// Person adaptation: see EvalOptions::adaptToPerson.
// Splits: "recording" = leave one recording out (train on the others, test on it, for each
// recording); "time" = train on the first 70 % of every recording, test on the rest; "auto" =
// recording when there are at least two recordings, else time.
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "avatar/learning/dynamics_training.h"
#include "avatar/learning/evaluation_metrics.h"

namespace mimic::avatar {

struct EvalOptions {
  TrainOptions train;
  std::string split = "auto";  // "recording", "time" or "auto"
  double testFraction = 0.3;   // for "time"
  int plotCases = 6;           // transitions kept with their predictions (see distinctRegions)
  bool distinctAxes = true;    // at most one kept transition per axis
  bool distinctRegions = true;  // first the largest of each face region, then the others
  // Adapt the Hammerstein models to each test person's amplitude scales (person_adaptation.h),
  // as `mimic calibrate` does, from data of that person that is not tested on: with the
  // "recording" split, the transitions lying wholly in the other half of the test recording
  // (those of its first half set the scales for its second half and vice versa; a transition
  // whose window crosses the middle sets none, and is scaled only by transitions starting
  // after its window); with the "time" split, the training part of the same recording. Only
  // the transitions' amplitudes are used, never their timing. The linear models and the
  // interpolations have no amplitude scale. Each fold reports the factors it used
  // (folds[].person_adaptation).
  bool adaptToPerson = true;
};

inline constexpr const char* kEvalMethods[] = {
    "hammerstein", "arx", "smoothstep", "linear_interp", "hammerstein_ls", "arx_ls"};
constexpr int kEvalMethodCount = 6;

// One held-out transition with every method's prediction (for Figure 5.4-style plots).
struct EvalCase {
  std::string recording;
  int marker = 0;
  int axis = 0;
  StepRecord record;
  std::vector<double> prediction[kEvalMethodCount];
  double error[kEvalMethodCount] = {};
};

struct EvalResult {
  nlohmann::json report;        // what eval-dynamics --json prints
  std::vector<EvalCase> cases;  // plotCases large test transitions (see distinctRegions),
                                // largest first
};

core::Result<EvalResult> evaluateDynamics(std::span<const LandmarkTrack> tracks,
                                          const EvalOptions& options);

}  // namespace mimic::avatar
