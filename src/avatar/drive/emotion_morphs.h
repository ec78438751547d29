// Avatars whose morph targets name emotions (VRM presets joy/angry/sorrow/fun/surprised,
// RobotExpressive's Angry/Surprised/Sad): driven from the expression reading's nearest dominant
// direction, by its label, at the reading's intensity.
//
// Label -> morph by synonyms, case-insensitive: joy (joy, happy, fun, smile), sadness (sad,
// sorrow), anger (angry, anger), surprise (surprised, surprise), fear (fear, afraid, scared),
// disgust (disgust, disgusted). A direction whose label has no morph leaves the face neutral.
// Simplification (stated): such an avatar has no landmarks for the per-marker motion models, so
// each weight approaches its target through a critically damped second-order system (time
// constant 0.12 s: smooth start and stop, no overshoot), not the identified Hammerstein models.
// Thread safety: none; one owner. No allocation after create().
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "avatar/model/avatar_model.h"

namespace mimic::avatar {

class EmotionMorphs {
 public:
  // nullopt when no direction label finds a morph.
  static std::optional<EmotionMorphs> create(const AvatarModel& model,
                                             const std::vector<std::string>& directionLabels);

  // The reading: nearest direction (-1: neutral or lost) and intensity in [0, 1].
  void setTarget(int direction, float intensity);
  void step(double dtSeconds, std::span<float> weights);
  // The channel each direction drives (-1: none), for messages and tests.
  const std::vector<int>& channelOfDirection() const { return channel_; }
  std::string describe(const AvatarModel& model, const std::vector<std::string>& labels) const;

 private:
  std::vector<int> channel_;           // per direction
  std::vector<double> target_, value_, velocity_;  // per model channel
};

}  // namespace mimic::avatar
