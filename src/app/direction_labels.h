// What each dominant direction of a person model reads as (issue 11 item 6): the EMFACS emotion
// of the default head's ARKit pose at the direction's disk point (the avatar control map CMa
// there; avatar/retarget/emfacs_labels.h), beside the landmark-geometry label that calibration
// suggests (analysis/manifold/expression_labels.h). `mimic calibrate` names each direction by
// its EMFACS reading where there is one and by the landmark geometry otherwise; `mimic label`
// lists both and renames.
#pragma once

#include <string>
#include <vector>

#include "analysis/person_model/person_model.h"
#include "avatar/model/avatar_model.h"
#include "avatar/retarget/emfacs_labels.h"
#include "core/error.h"

namespace mimic::app {

struct DirectionReading {
  std::vector<float> pose;                   // the default head's weights at the direction (CMa)
  std::vector<avatar::EmotionScore> scores;  // every emotion, best first
  std::string emfacs;                        // the best emotion, "" below emotionLabel's threshold
};

// One reading per direction of `m`, on `head` (the generated default head); fails when the
// default head's expression space cannot be built for `m` (RetargetMap::build's reason).
core::Result<std::vector<DirectionReading>> readDirections(const analysis::PersonModel& m,
                                                           const avatar::AvatarModel& head);

// Calibration's labels: each direction's EMFACS emotion where it has one; the other labels are
// left as they are (the landmark suggestion). Returns how many labels came from EMFACS.
int takeEmfacsLabels(analysis::PersonModel& m, const std::vector<DirectionReading>& readings);

}  // namespace mimic::app
