// Adapting the motion models to one person: their amplitude scales (issue 4, thesis 5.2.2.1).
//
// The Hammerstein models are identified on amplitude-normalised trajectories (one pooled model,
// dynamics_training.h) and mapped back per axis by the axis's amplitude scale: the saturation of
// N sits at a fixed multiple of how far that axis usually moves. How far a marker usually moves
// is a property of the person, not of the marker: a person who laughs with the mouth wide open
// makes 0.3 iod mouth moves as routinely, and as fast, as another makes 0.15 iod ones. Scales
// taken from other people make such a person's ordinary moves look "large", so the saturation
// slows them down (measured in docs/dynamics.md: leave-one-recording-out, the unadapted model
// only ties linear ARX).
//
// The person's scale of an axis is the median |target - start| of their transitions on it: the
// commands' sizes, an input of the model, never how fast the person moved. Axes with fewer than
// minAxisTransitions of the person's transitions use the person's overall factor instead: the
// median over all their transitions of |amplitude| / the reference scale of the axis.
// `mimic calibrate` measures this on the calibration video and stores the adapted dynamics in
// the person model; `eval-dynamics` measures it on data of the test person that it does not test
// on (see dynamics_evaluation.h).
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <vector>

#include "avatar/learning/dynamics_training.h"
#include "avatar/learning/landmark_track.h"
#include "avatar/learning/transitions.h"
#include "avatar/motion/dynamics_params.h"

namespace mimic::avatar {

struct PersonScales {
  std::vector<double> scale;  // per axis (iod)
  std::vector<int> count;     // the person's transitions per axis
  double factor = 1;          // median |amplitude| / reference scale over all transitions
  int transitions = 0;
  int ownAxes = 0;  // axes whose scale is their own median (the others: factor x reference)
};

// transitions: the person's (any axes, indices into referenceScale). No transition: the
// reference scales, factor 1.
PersonScales personAmplitudeScales(std::span<const Transition> transitions,
                                   std::span<const double> referenceScale,
                                   int minAxisTransitions = 5);

// Fails, naming the first axis without one, unless every axis has an amplitude scale.
core::Result<void> checkAmplitudeScales(const DynamicsParams& params);

// The models rescaled from their current amplitude scale (AxisDynamics::amplitudeScale) to the
// person's: model' = rescaledModel(model, personScale / amplitudeScale). Everything else (axes,
// ARX part, noise) is unchanged. Errors: "axes[i] (marker m) has no amplitude scale ..." (files
// written before they were stored: retrain with train-dynamics); "<track>: <why it cannot be
// aligned>"; "<track>: only n transitions found (need at least minScaleTransitions ...)".
// report (optional) receives what was measured.
core::Result<DynamicsParams> adaptDynamicsToPerson(const DynamicsParams& params,
                                                   const LandmarkTrack& track,
                                                   const TrainOptions& options,
                                                   nlohmann::json* report = nullptr);

// The same from measured scales (for tests and the evaluation). Axes whose scale is unknown (0)
// or unchanged are left as they are; the others get "/person" appended to their source.
DynamicsParams rescaledDynamics(const DynamicsParams& params, const PersonScales& person);

}  // namespace mimic::avatar
