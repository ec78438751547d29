// Estimation of the command-noise AR process (ar_process.h, thesis 5.2.2.2: identified
// following Box-Jenkins) from the measured noise.
//
// The measured noise comes in short pieces (one per transition), so both estimators pool many
// segments: Yule-Walker from the pooled biased autocovariance (Levinson-Durbin), and Burg with
// the reflection coefficients computed over all segments at once (no samples across segment
// boundaries). Burg is the default: better on short segments, and always stationary.
#pragma once

#include <span>
#include <vector>

#include "avatar/motion/ar_process.h"

namespace mimic::avatar {

ArProcess fitYuleWalker(std::span<const std::vector<double>> segments, int order);
ArProcess fitBurg(std::span<const std::vector<double>> segments, int order);

}  // namespace mimic::avatar
