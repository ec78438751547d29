// How analysed faces become the avatar's expression: one class per drive behind this interface
// (DESIGN.md "two animation paths, both kept", and the two that serve avatars the thesis chain
// cannot reach):
//   mimic_drive.h     the thesis's Mimic Game (4.3 + ch. 5): manifold point -> CMa -> motion models
//   retarget_drive.h  4.2.2: appearance -> map A -> weights, every frame
//   landmark_drive.h  without a person model: the landmarks are the motion models' targets
//   emotion_drive.h   emotion-named morphs, from the reading's label and intensity
// AvatarDriver (avatar_driver.h) owns the drives, the state they share (the solved weights, the
// animated markers) and the head; a new drive is a new class here and one line where the driver
// is created, without editing the others.
// Whether the face is present (lost or not) is the driver's: observe() and observeDisk() return
// true when the observation gave the drive a target, which makes the face present; a face lost
// (or not tracked) reaches observeLost() and makes it absent. step() is told which.
// Thread safety: none; the driver's owner (the display thread).
#pragma once

#include <opencv2/core/types.hpp>
#include <span>

#include "analysis/fitting/face_fit.h"
#include "analysis/person_model/expression_reader.h"
#include "avatar/avatar_pose.h"

namespace mimic::avatar {

class ExpressionDrive {
 public:
  virtual ~ExpressionDrive() = default;
  virtual DriveMode mode() const = 0;

  // One tracked face (face.ok()) and, with a person model, its manifold reading (valid or not).
  virtual bool observe(const analysis::FaceFit& face,
                       const analysis::ExpressionReading& reading) = 0;
  // Interactive control (thesis 4.3.3): the disk point the user drags.
  virtual bool observeDisk(cv::Point2f point) = 0;
  virtual void observeLost() {}
  // This drive takes over from the one before, whose pose is on screen (the solver's weights):
  // returns true when it set a target from that pose (the face then counts as present), false
  // when presence carries over unchanged.
  virtual bool enter() { return false; }
  // Advances by dt and writes the avatar's weights (one per AvatarModel channel).
  virtual void step(double dtSeconds, bool lost, std::span<float> weights) = 0;
};

}  // namespace mimic::avatar
