// A normalised shape (the AAM's Procrustes frame) in texture-reference-frame pixels: each point
// scaled by frameScale and moved by frameOffset. Shared by the AAM and the fitter.
#pragma once

#include <Eigen/Core>

#include "analysis/aam/aam_model.h"

namespace mimic::analysis {

Eigen::VectorXf framePixels(const AamModelData& d, const Eigen::VectorXf& shape);

}  // namespace mimic::analysis
