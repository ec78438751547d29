// Identification of the closed-loop Hammerstein model (hammerstein.h, thesis 5.2.2.1) from
// recorded transitions: the step records it is fitted on, their simulation error, and the fit.
//
// identifyHammerstein: over-parameterised least squares on the equation error
// (every product b_j c_m is a free parameter), rank-1 SVD separation of the b c^T matrix,
// alternating least squares with c >= 0 (exact non-negative LS by active-set enumeration),
// then optionally a Levenberg-Marquardt refinement of the simulation (output) error, the
// quantity the evaluation measures, with b >= 0 (no initial counter-move). The identified model must pass
// checkStability (hammerstein.h) over the trained amplitude range.
#pragma once

#include <span>
#include <vector>

#include "avatar/learning/transitions.h"
#include "avatar/motion/hammerstein.h"
#include "core/error.h"

namespace mimic::avatar {

// One identification / evaluation sample: a command u and the recorded output y.
struct StepRecord {
  std::vector<double> u, y;  // same length
  int history = 1;           // y[0..history) are initial conditions when simulating
  int switchIndex = 0;
  int settleIndex = 0;
  double amplitude = 1;  // |target - start| (> 0), normalises errors
};

// u = start before the switch, target from it; history = switchIndex + 1. restStart: the
// history samples are the start value (the system at rest there, as the interpolation baselines
// and the runtime assume) instead of the recorded samples, whose tracker jitter would otherwise
// enter the simulation as a spurious initial velocity.
StepRecord toStepRecord(const Transition& t, bool restStart = false);

// RMS over samples k >= history of (simulated - recorded) / amplitude, each record weighted by
// its number of samples.
double simulationRms(const HammersteinModel& model, std::span<const StepRecord> records);

struct IdentifyOptions {
  int p = 2;                                   // AR order (including the integrator)
  int q = 2;                                   // input order
  std::vector<double> scaleFactors{0.5, 2.0};  // N scales, x median |amplitude|
  bool linear = false;                         // ARX baseline: N(e) = e
  int alsIterations = 50;
  bool refine = true;  // simulation-error Levenberg-Marquardt
  int refineIterations = 40;
  // Refinement cost: mean squared error per transition, summed (each transition weighs the same,
  // like the held-out evaluation); false: per sample (long windows weigh more).
  bool weightPerTransition = true;
};

struct IdentifyResult {
  HammersteinModel model;
  double equationRms = 0;      // weighted equation-error RMS (per amplitude)
  double simulationRmsLs = 0;  // simulation RMS before refinement
  double simulationRms = 0;    // after refinement (== simulationRmsLs when refine is off)
  int alsIterations = 0;
  StabilityReport stability;
};

// Fails when the records are too few for the parameter count or no stable model is found.
core::Result<IdentifyResult> identifyHammerstein(std::span<const StepRecord> records,
                                                 const IdentifyOptions& options);

}  // namespace mimic::avatar
