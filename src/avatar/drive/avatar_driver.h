// Drives the avatar from analysed faces: the display thread's AvatarPose at display rate.
//
// Three drives behind one interface (DESIGN.md "two animation paths, both kept"):
//   mimic     (the thesis's Mimic Game, 4.3 + ch. 5; the default with a person model): the
//             frame's point on the person's expression manifold -> the avatar's control map
//             CMa (RetargetMap::atDisk) -> the avatar pose there -> its landmark displacements
//             (LandmarkRetargeter basis) -> motion-model targets; the per-marker Hammerstein
//             models move the markers with human dynamics at display rate and the weights are
//             solved from the animated markers. Capture noise off the manifold never reaches the
//             avatar; when the face is lost the targets are dropped and the face relaxes to
//             neutral through the same dynamics. A dragged disk point drives the same way.
//   retarget  (4.2.2): the frame's appearance c -> A (RetargetMap::apply) -> weights, every
//             frame, no motion model (lip-accurate copying, tracker noise included); a lost
//             face relaxes the weights to the neutral with a 0.3 s time constant.
//   landmarks (without a person model): the frame's 68 landmarks, in the canonical face frame
//             relative to the person's neutral (estimated online as a running median, since
//             faces rest most of the time), are the motion-model targets.
// Which avatars (issue 11 item 3), in this order: the avatar's 68 landmark vertices (stored in
// the file as on the default head, or from a sidecar, or found automatically on a render:
// render/gl/avatar_correspondence.h, filled in before the driver is created): solved on the
// avatar itself; ARKit-named morphs (e.g. Ready Player Me, facecap) without landmarks, or whose
// landmarks were found automatically (arkitByName): everything is solved on the generated
// default head and its weights go to the avatar's channels of the same ARKit name, as "perfect
// sync" avatars are driven. Why not the found landmarks for those: on franck.webm's laughs the
// landmark route follows Franck's landmarks closer on the avatar's own vertices (RMS mouth error
// 0.070 vs 0.108 IOD on RPM, 0.056 vs 0.087 on facecap), but that is the quantity it minimises,
// and its poses come out lopsided (RPM: mouthUpperUpLeft 0.92 vs Right 0.23, the mouth opened by
// viseme_aa instead of jawOpen) where the name route gives the symmetric open laugh Franck shows;
// a sidecar written by hand is trusted and takes the landmark route;
// emotion-named morphs (emotion_morphs.h), from the reading's label and intensity (mimic only).
// Otherwise only the head turns and expressionNote() says why.
// Head yaw/pitch/roll come with the face (FaceFit::headPose, renderer convention); yaw and pitch
// relative to their running medians (the person's rest pose towards the camera); smoothed with a
// 0.1 s exponential filter; back to straight ahead when the face is lost.
// Thread safety: none; one owner (the display thread). No allocation per observe()/step().
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/fitting/face_fit.h"
#include "analysis/person_model/expression_reader.h"
#include "avatar/avatar_pose.h"
#include "avatar/drive/emotion_morphs.h"
#include "avatar/model/avatar_model.h"
#include "avatar/motion/dynamics_params.h"
#include "avatar/motion/motion_models.h"
#include "avatar/motion/motion_signals.h"
#include "avatar/retarget/landmark_retarget.h"
#include "avatar/retarget/retarget_map.h"
#include "core/error.h"

namespace mimic::avatar {

enum class DriveMode { kMimic, kRetarget, kLandmarks };
const char* toString(DriveMode mode);  // "mimic", "retarget", "landmarks"

class AvatarDriver {
 public:
  // Without landmark vertices in the avatar, the driver still produces the head rotation
  // (weights stay 0) and `expressionNote()` says why. With a reader (person model), the
  // avatar's expression space and map A are built (RetargetMap) and mimic is the drive; when
  // that fails, expressionNote() says why and the drive is landmarks.
  // arkitByName: an avatar with ARKit-named morphs takes the name route even when it has
  // landmark vertices (the caller passes true when they were found automatically, see above).
  static core::Result<AvatarDriver> create(const AvatarModel& model,
                                           const DynamicsParams& dynamics, uint64_t seed,
                                           const analysis::ExpressionReader* reader = nullptr,
                                           bool arkitByName = false);

  bool supports(DriveMode mode) const;
  // Switches the drive (ignored when unsupported); the motion state carries over.
  void setMode(DriveMode mode);
  DriveMode mode() const { return mode_; }

  // The person's neutral shape in image pixels (any scale/position); replaces the estimate.
  void setPersonNeutral(const analysis::Shape68& neutralPx);
  // One analysed frame: its fit and (with a person model) its manifold reading.
  void observe(const analysis::FaceFit& face, const analysis::ExpressionReading& reading = {});
  // Interactive control: the disk point the user drags (mimic: through CMa; landmarks: the
  // person's shape synthesised there). Needs a reader; no head pose change.
  void observeDisk(cv::Point2f point);
  void observeLost();
  void step(double dtSeconds);

  const AvatarPose& pose() const { return pose_; }
  std::span<const float> weights() const { return pose_.weights; }
  HeadRotation head() const { return pose_.head; }
  const std::string& expressionNote() const { return note_; }
  // How expressions reach this avatar: "landmark vertices", "ARKit names (default head)",
  // "emotion morphs" or "" (head pose only).
  const std::string& route() const { return route_; }
  const RetargetMap* retargetMap() const { return map_.get(); }
  void setNoise(bool on) { motion_.setNoiseEnabled(on); }
  MotionModels& motion() { return motion_; }

 private:
  AvatarDriver(MotionModels motion, std::optional<LandmarkRetargeter> retarget,
               size_t solveChannels, size_t channels);
  void publish();  // solved_ -> pose_.weights (through transfer_ on the name route)
  void setShapeTargets(const analysis::Shape68& shapePx);
  void setWeightTargets();  // from target_ (avatar weights) through the landmark basis
  void observePose(const analysis::FaceFit& face);
  void stepHead(double dt);

  MotionModels motion_;
  std::optional<LandmarkRetargeter> retarget_;
  std::unique_ptr<RetargetMap> map_;  // with a person model
  const analysis::ExpressionReader* reader_ = nullptr;
  DriveMode mode_ = DriveMode::kLandmarks;
  std::string note_, route_;
  std::vector<std::pair<int, int>> transfer_;  // (default-head channel, avatar channel)
  std::optional<EmotionMorphs> emotions_;
  std::vector<float> solved_;  // weights of the model solved on (the avatar or the default head)
  Shape68 neutral_{};        // motion models' neutral (canonical)
  Shape68 personNeutral_{};  // the person's neutral (canonical)
  bool haveNeutral_ = false, fixedNeutral_ = false;
  Shape68 scratch_{}, displacement_{};
  std::vector<double> targets_;
  bool lost_ = true;
  std::vector<float> target_;  // avatar weights: mimic's CMa pose, retarget's A output
  std::vector<Eigen::Vector2d> markers_;
  // Head pose: raw target, running medians.
  float yawRaw_ = 0, pitchRaw_ = 0, rollRaw_ = 0, yawMedian_ = 0, pitchMedian_ = 0;
  bool havePose_ = false;
  AvatarPose pose_;
};

}  // namespace mimic::avatar
