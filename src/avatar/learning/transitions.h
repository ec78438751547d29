// Step-like transitions in motion signals: a plateau, a move, a new plateau (thesis 5.2.1).
//
// The thesis observes that a marker's displacement between two expressions looks like the step
// response of a controlled system (acceleration, inflection, damping). The motion models are
// identified and evaluated on such transitions, so they are found automatically here:
//  1. split the signal into runs of valid samples; estimate the tracker jitter (jitterStd);
//  2. smooth (Gaussian, sigma = 1 sample) for detection only; velocity by central difference;
//  3. a move is a run of same-sign velocity above velocityJitter x the jitter-induced velocity
//     std (with hysteresis at half that);
//  4. it is kept when plateauSamples before and after it stay within plateauTolerance x the
//     amplitude, the amplitude exceeds both minAmplitudeIod and minAmplitudeJitter x jitter,
//     and the move lasts at most maxMoveSamples.
// The command is taken to step from start to target switchLead samples before the onset (the
// first sample departing by onsetFraction of the amplitude); the settle index is where the
// smoothed signal enters and stays within settleFraction of the amplitude around the target.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace mimic::avatar {

struct TransitionOptions {
  int plateauSamples = 3;           // 120 ms at 25 Hz
  double plateauTolerance = 0.15;   // plateau range, fraction of |amplitude|
  double minAmplitudeIod = 0.012;   // absolute floor (iod units)
  double minAmplitudeJitter = 8.0;  // and relative to the jitter std
  double velocityJitter = 3.0;      // move threshold, in jitter-induced velocity stds
  double onsetFraction = 0.05;
  double settleFraction = 0.1;
  int switchLead = 2;       // command switch = onset - switchLead
  int historySamples = 3;   // recorded samples kept before the switch
  int maxMoveSamples = 50;  // 2 s
  int maxTailSamples = 6;   // samples kept after settling (beyond the post plateau)
};

// One transition of one axis. y holds the raw recorded signal over the window; indices are
// relative to the window (y[0] is signal[begin]).
struct Transition {
  int recording = 0;
  int axis = 0;
  int begin = 0;        // index of y[0] in the signal
  int switchIndex = 0;  // command is startValue before, targetValue from here on
  int settleIndex = 0;  // recorded signal within settleFraction of the target from here on
  std::vector<double> y;
  double startValue = 0;   // mean of the pre plateau (smoothed)
  double targetValue = 0;  // mean of the post plateau (smoothed)

  double amplitude() const { return targetValue - startValue; }
  int durationSamples() const { return settleIndex - switchIndex; }
};

struct TransitionCounts {
  int moves = 0;  // velocity runs examined
  int accepted = 0;
  int rejectedPlateau = 0;    // no flat plateau before or after
  int rejectedAmplitude = 0;  // too small, or amplitude sign disagrees with the move
  int rejectedEdge = 0;       // too close to the start/end of a valid run
  int rejectedLong = 0;       // move longer than maxMoveSamples
  TransitionCounts& operator+=(const TransitionCounts& o);
};

// Zero-phase Gaussian smoothing (sigma = 1 sample, radius 3, renormalised at the ends), the
// detection filter; also used to strip tracker jitter before the model inversion.
std::vector<double> smoothSignal(std::span<const double> x);

// The upper median (element n/2 in sorted order) of v; NaN when v is empty.
double medianOf(std::vector<double> v);

// Finds the transitions of one signal (NaN = invalid sample). Deterministic; thread-safe.
std::vector<Transition> extractTransitions(std::span<const double> signal, int recording, int axis,
                                           const TransitionOptions& options,
                                           TransitionCounts* counts = nullptr);

}  // namespace mimic::avatar
