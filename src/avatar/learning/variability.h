// Motion variability as command noise (thesis 5.2.2.2, after Harris & Wolpert 1998).
//
// "By inverting the input-output relationship of our dynamical system, we can even learn the
// properties of this noise from the motion data itself": for each recorded transition the
// command e*[k] that makes the model reproduce the recorded y exactly is recovered, and its
// deviation from the nominal command e[k] = u[k] - y[k-1] is the command perturbation
// delta[k] = e*[k] - e[k]. The thesis finds std(delta) linear in the command amplitude
// (Figure 5.6); after normalisation n[k] = delta[k] / e[k] (so that e* = e (1 + n), eq. 5.6) the
// noise is taken as stationary and fitted with an AR(3) process (ar_fit.h).
//
// Inversion: y is linear in v = N(e*) given the recorded past, so v is the solution of a
// lower-triangular convolution system; it is solved in the least-squares sense with a tiny ridge
// towards the nominal N(e) (exact when b_1 is well away from 0, and still well-posed when
// B(q) has zeros outside the unit circle), then e* = N^-1(v).
// Measurement noise of the tracker is inverted too, and amplified (the inverse of a low-pass
// system is a high-pass one): training therefore smooths the recorded trajectory (zero-phase,
// smoothSignal) before inverting; what jitter remains shows as the intercept of the
// std-vs-amplitude fit.
#pragma once

#include <span>
#include <vector>

#include "avatar/learning/hammerstein_identification.h"
#include "avatar/motion/dynamics_params.h"  // NoiseAmplitudeFit

namespace mimic::avatar {

struct CommandPerturbation {
  std::vector<double> delta;       // e*[k] - e[k], 0 before the switch, within +-3 amplitude
  std::vector<double> eNominal;    // u[k] - y[k-1]
  std::vector<double> normalized;  // n[k] = delta / e on the leading stretch where
                                   // |e| >= minCommandFraction * amplitude (clamped to +-3)
  double stdDelta = 0;             // std of delta over [switchIndex, settleIndex)
  double amplitude = 0;
};

CommandPerturbation recoverCommandPerturbation(const HammersteinModel& model,
                                               const StepRecord& record,
                                               double minCommandFraction = 0.3);

// The std-vs-amplitude line through (amplitudes, stds), with its significance.
NoiseAmplitudeFit fitNoiseVsAmplitude(std::span<const double> amplitudes,
                                      std::span<const double> stds);

}  // namespace mimic::avatar
