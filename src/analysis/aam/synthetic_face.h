// A generic frontal 68-point face (iBUG convention), for synthetic tests, benchmarks and
// default layouts. Not a measured template: proportions are hand-set and plausible.
#pragma once

#include "analysis/aam/shape_alignment.h"

namespace mimic::analysis {

// Face about 90 units wide and 110 high (jaw to brows), centred on `centre` (image y down),
// multiplied by `scale`. Point 0 is on the image left (the subject's right), as in iBUG.
Shape68 syntheticFrontalFace(float scale = 1.f, cv::Point2f centre = {0.f, 0.f});

}  // namespace mimic::analysis
