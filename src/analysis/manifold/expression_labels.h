// Suggested emotion label of a dominant direction from its landmark geometry (issue 3, item 7).
//
// The thesis labels the directions a posteriori by looking at them (3.2.3.2, Figure 3.13);
// here a few FACS-like measurements of the direction's synthesised shape against the neutral
// shape give a suggestion a person can edit. All measurements are differences
// (expression - neutral) in units of the neutral's inter-ocular distance (IOD, between the eye
// centres), in a frame with y pointing down, after aligning the expression to the neutral by
// a similarity on the rigid points (eye corners 36, 39, 42, 45 and nose 27-30, 31-35).
//   cornerLift    mouth corners (48, 54) up, relative to the nose base (33)
//   mouthOpen     inner-lip gap (66 - 62)
//   mouthWidth    corner-to-corner distance (54 - 48)
//   upperLipRaise upper lip centre (51) up, relative to the nose base
//   browRaise     mean brow (17-26) height above the eye centres
//   innerBrowRaise inner brow ends (21, 22) height above the eye centres
//   browGap       distance between the inner brow ends (21, 22)
//   eyeOpen       mean eyelid gap (37/38-41/40 and 43/44-47/46)
// Rules, with t = `threshold` (default 0.04 IOD), first match wins:
//   surprise  browRaise > t and mouthOpen > 2t and eyeOpen > -t/2 and mouthWidth < 2t
//             (eyes not squeezed, mouth dropped rather than stretched: a laugh also raises
//             the brows and opens the mouth, see franck.webm)
//   fear      innerBrowRaise > t and eyeOpen > t/2 and mouthWidth > t
//   joy       cornerLift > t and mouthWidth > t   (AU12 pulls the corners up *and out*: crying
//             squeezes the eyes and can lift the corners, looking down shortens the
//             nose-to-corner distance, neither widens the mouth)
//   disgust   upperLipRaise > t and cornerLift <= t/2 and browRaise < t/2
//   anger     browRaise < -t/2 and browGap < -t/2                     (brows down, together)
//   sadness   cornerLift < -t/2 and innerBrowRaise > t/2 and mouthWidth < t   (corners down,
//             not out)
//   otherwise "unlabelled" (never a guess).
// Pure function.
#pragma once

#include <string>
#include <vector>

#include "analysis/aam/aam_model.h"
#include "analysis/aam/shape_alignment.h"
#include "analysis/manifold/dominant_directions.h"

namespace mimic::analysis {

struct ExpressionFeatures {
  float cornerLift = 0, mouthOpen = 0, mouthWidth = 0, upperLipRaise = 0;
  float browRaise = 0, innerBrowRaise = 0, browGap = 0, eyeOpen = 0;
};

struct ExpressionLabel {
  std::string label;  // "joy", "surprise", "fear", "disgust", "anger", "sadness", "unlabelled"
  ExpressionFeatures features;
};

ExpressionFeatures expressionFeatures(const Shape68& neutral, const Shape68& expression);
ExpressionLabel suggestLabel(const Shape68& neutral, const Shape68& expression,
                             float threshold = 0.04f);

// One suggestion per dominant direction: the AAM shape at neutral + direction against the AAM
// shape at the neutral.
std::vector<ExpressionLabel> labelDirections(const AamModel& aam, const DominantDirections& dirs,
                                             float threshold = 0.04f);

}  // namespace mimic::analysis
