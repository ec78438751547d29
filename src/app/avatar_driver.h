// Drives the avatar from analysed faces: landmarks -> motion-model targets -> animated markers
// -> blendshape weights, plus the head rotation. Main thread, at display rate.
//
//   observe(face)       a tracked face: its 68 landmarks are put in the canonical face frame
//                       (rigid motion removed), expressed relative to the person's neutral and
//                       added to the motion models' neutral: those are the targets;
//   observeShape(s)     the same from a synthesised shape (interactive control on the disk);
//   step(dt)            advances the motion models (thesis ch. 5: the avatar moves with learned
//                       human dynamics, not by copying the tracker) and solves the weights
//                       (LandmarkRetargeter) from the animated markers.
// The person's neutral comes from the person model when there is one (the AAM shape of the
// manifold neutral); otherwise it is estimated online as a running per-coordinate median
// (stochastic sign updates), since faces rest most of the time. Head yaw/pitch/roll come with
// the face (FaceFit::headPose, renderer convention); yaw and pitch relative to their running
// medians (the person's rest pose towards the camera); all three smoothed with a 0.1 s
// exponential filter.
// Thread safety: none; one owner. No allocation per step.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "analysis/aam/shape_alignment.h"
#include "analysis/fitting/face_fit.h"
#include "avatar/model/avatar_model.h"
#include "avatar/motion/dynamics_params.h"
#include "avatar/motion/motion_models.h"
#include "avatar/motion/motion_signals.h"
#include "avatar/retarget/landmark_retarget.h"
#include "core/error.h"
#include "render/gl/avatar_renderer.h"

namespace mimic::app {

class AvatarDriver {
 public:
  // Without landmark vertices in the avatar, the driver still produces the head rotation
  // (weights stay 0) and `expressionNote()` says why.
  static core::Result<AvatarDriver> create(const avatar::AvatarModel& model,
                                           const avatar::DynamicsParams& dynamics, uint64_t seed);

  // The person's neutral shape in image pixels (any scale/position); replaces the estimate.
  void setPersonNeutral(const analysis::Landmarks& neutralPx);
  void observe(const analysis::FaceFit& face);
  void observeShape(const analysis::Landmarks& shapePx);  // no head pose change
  void observeLost();
  void step(double dtSeconds);

  std::span<const float> weights() const { return weights_; }
  render::HeadRotation head() const { return head_; }
  const std::string& expressionNote() const { return note_; }
  void setNoise(bool on) { motion_.setNoiseEnabled(on); }
  avatar::MotionModels& motion() { return motion_; }

 private:
  AvatarDriver(avatar::MotionModels motion, std::optional<avatar::LandmarkRetargeter> retarget,
               size_t channels, std::string note);
  void setTargets(const analysis::Landmarks& shapePx);

  avatar::MotionModels motion_;
  std::optional<avatar::LandmarkRetargeter> retarget_;
  std::string note_;
  avatar::Shape68 neutral_{};        // motion models' neutral (canonical)
  avatar::Shape68 personNeutral_{};  // the person's neutral (canonical)
  bool haveNeutral_ = false, fixedNeutral_ = false;
  avatar::Shape68 scratch_{}, displacement_{};
  avatar::Similarity toCanonical_;   // of the last shape given to setTargets()
  std::vector<double> targets_;
  bool lost_ = true;
  std::vector<float> weights_;
  std::vector<Eigen::Vector2d> markers_;
  // Head pose: raw target, running medians, smoothed output.
  float yawRaw_ = 0, pitchRaw_ = 0, rollRaw_ = 0, yawMedian_ = 0, pitchMedian_ = 0;
  bool havePose_ = false;
  render::HeadRotation head_;
};

}  // namespace mimic::app
