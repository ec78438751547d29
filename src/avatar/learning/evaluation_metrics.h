// The per-transition pieces of the held-out evaluation (dynamics_evaluation.h): the error of a
// prediction, the interpolation baselines, the oracle smoothstep, the jitter floor, and the time
// split of a track. Exposed so that tests can give each a case with a known answer. Plain
// functions, thread-safe.
#pragma once

#include <span>
#include <utility>
#include <vector>

#include "avatar/learning/hammerstein_identification.h"
#include "avatar/learning/landmark_track.h"

namespace mimic::avatar {

// RMS over samples k >= r.history of (pred[k] - reference[k]) / r.amplitude (non-finite
// differences count 1e3 amplitudes); 0 when there are no such samples.
double transitionError(const StepRecord& r, std::span<const double> pred,
                       std::span<const double> reference);
// The interpolation baselines: r.y before r.history, then start + (target - start) s(t) with
// t = clamp((k - r.switchIndex) / duration, 0, 1) and s(t) = 3t^2 - 2t^3 (smooth) or t.
std::vector<double> interpolatedPrediction(const StepRecord& r, double start, double target,
                                           int duration, bool smooth);
// oracle_smoothstep of one transition: the smoothstep duration in 1..60 samples with the least
// transitionError against r.y (the first on ties), that error, and the same prediction's error
// against `smoothed`.
struct OracleSmoothstep {
  int duration = 0;
  double error = 0;
  double errorVsSmoothed = 0;
};
OracleSmoothstep oracleSmoothstep(const StepRecord& r, double start, double target,
                                  std::span<const double> smoothed);
// jitter_floor of one transition: transitionError of smoothSignal(r.y) against r.y.
double jitterFloorError(const StepRecord& r);

// Splits a track at a fraction of its frames (for the "time" split); names get ":train" and
// ":test" suffixes.
std::pair<LandmarkTrack, LandmarkTrack> splitTrack(const LandmarkTrack& track, double testFraction);

}  // namespace mimic::avatar
