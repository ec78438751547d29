// PNG figures of the motion models, in the style of the thesis (drawn with OpenCV):
//   step_responses.png      Figure 5.4: held-out transitions, recorded vs Hammerstein vs ARX
//   noise_vs_amplitude.png  Figure 5.6: std of the recovered command perturbation vs amplitude
//   noise_clusters.png      Figure 5.7: the noise clusters on the neutral face
//   amplitude_settling.png  normalised model step responses at several amplitudes (the
//                           amplitude-dependent settling that the nonlinearity N produces)
// Used by `mimic eval-dynamics --plots <dir>`.
#pragma once

#include <string>
#include <vector>

#include "avatar/learning/dynamics_evaluation.h"

namespace mimic::avatar {

// Writes the four figures into dir (created if needed); returns the paths written.
core::Result<std::vector<std::string>> writeDynamicsPlots(const std::string& dir,
                                                          const EvalResult& eval,
                                                          const DynamicsParams& params,
                                                          const VariabilityData& variability);

}  // namespace mimic::avatar
