// The emotion drive: avatars whose morph targets name emotions and that have neither landmark
// vertices nor ARKit names (RobotExpressive; VRM presets): the reading's nearest direction, by its
// label, at the reading's intensity (EmotionMorphs, emotion_morphs.h). Shown as "mimic": it is
// the manifold reading that drives it. Needs a person model.
// Thread safety: none; one owner (AvatarDriver). No allocation per observe()/step().
#pragma once

#include "avatar/drive/emotion_morphs.h"
#include "avatar/drive/expression_drive.h"

namespace mimic::avatar {

class EmotionDrive final : public ExpressionDrive {
 public:
  explicit EmotionDrive(EmotionMorphs morphs) : morphs_(std::move(morphs)) {}

  DriveMode mode() const override { return DriveMode::kMimic; }
  // The reading sets the target (none: the neutral); a tracked face is present, so the head
  // follows it.
  bool observe(const analysis::FaceFit&, const analysis::ExpressionReading& reading) override {
    morphs_.setTarget(reading.valid ? reading.nearestDirection : -1, reading.radius);
    return true;
  }
  bool observeDisk(cv::Point2f) override { return true; }
  void observeLost() override { morphs_.setTarget(-1, 0); }
  void step(double dt, bool, std::span<float> weights) override { morphs_.step(dt, weights); }
  const EmotionMorphs& morphs() const { return morphs_; }

 private:
  EmotionMorphs morphs_;
};

}  // namespace mimic::avatar
