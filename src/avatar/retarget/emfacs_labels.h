// Emotion labels read from ARKit blendshape weights through the EMFACS prototypes (Friesen &
// Ekman's emotion action units; ARKit blendshapes are close to FACS action units).
//
//   joy       AU6 + AU12           cheekSquint, mouthSmile
//   sadness   AU1 + AU4 + AU15     browInnerUp, browDown, mouthFrown
//   surprise  AU1 + AU2 + AU5 + AU26   browInnerUp, browOuterUp, eyeWide, jawOpen
//   fear      AU1 + AU2 + AU4 + AU5 + AU20 + AU26   + mouthStretch
//   anger     AU4 + AU5 + AU7 + AU23   browDown, eyeWide, eyeSquint, mouthPress
//   disgust   AU9 + AU15 + AU16    noseSneer, mouthFrown, mouthLowerDown
// (left and right blendshapes both count.) An emotion's score is the mean weight of its
// prototype's blendshapes minus the mean weight of all the others, so a face that moves
// everything a little matches nothing; the best score under `minScore` gives no label.
// Pure functions.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avatar/model/avatar_model.h"

namespace mimic::avatar {

// The six emotions the prototypes read, in their order: the labels a direction can get from them.
inline constexpr std::array<std::string_view, 6> kEmfacsEmotions = {"joy",   "sadness", "surprise",
                                                                   "fear",  "anger",   "disgust"};

struct EmotionScore {
  std::string emotion;  // "joy", "sadness", "surprise", "fear", "anger", "disgust"
  double score = 0;
};

// Scores of every emotion, best first, for `weights` indexed like model.channels (channels
// without an ARKit name are ignored).
std::vector<EmotionScore> scoreEmotions(const AvatarModel& model, std::span<const float> weights);

// The best emotion, or "" when its score is below minScore.
std::string emotionLabel(const AvatarModel& model, std::span<const float> weights,
                         double minScore = 0.05);

}  // namespace mimic::avatar
