// Drives the avatar from analysed faces: the display thread's AvatarPose at display rate.
//
// Composes one ExpressionDrive at a time (expression_drive.h: mimic, retarget, landmarks,
// emotion), the ExpressionSolver the drives share (the landmark solve and the ARKit name
// transfer, expression_solver.h), the animated markers (marker_motion.h) and the HeadFollower
// (head_follower.h). step() returns the AvatarPose, a value the caller hands to the renderer, the
// trace and the outputs. Which drives exist, decided once in create():
//   - with a person model and a solver: mimic (the default) and retarget, over the person's map A
//     and control map CMa (RetargetMap); when the map cannot be built, expressionNote() says why
//     and the drive is landmarks;
//   - with a person model, no solver, and morphs named after the directions' labels: emotion
//     (shown as mimic);
//   - otherwise landmarks (with no solver: only the head turns, and expressionNote() says why).
// Switching drives hands the state over: the drive taking over starts from the pose on screen.
// With a reactor (setReactor, --react), the mimic drive aims at the reactor's decision instead of
// the face's reading: a rule's target disk point, the neutral, or the reading (mirror); the
// motion models make the transition. The other drives ignore the reactor.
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
#include "avatar/drive/expression_drive.h"
#include "avatar/drive/expression_solver.h"
#include "avatar/drive/head_follower.h"
#include "avatar/drive/marker_motion.h"
#include "avatar/drive/reactor.h"
#include "avatar/model/avatar_model.h"
#include "avatar/motion/dynamics_params.h"
#include "avatar/retarget/retarget_map.h"
#include "core/error.h"

namespace mimic::avatar {

class AvatarDriver {
 public:
  // arkitByName: an avatar with ARKit-named morphs takes the name route even when it has
  // landmark vertices (the caller passes true when they were found automatically:
  // expression_solver.h says why). `notes` (optional) receives the lines create() has to say
  // (the name route, the emotion morphs), in order.
  static core::Result<AvatarDriver> create(const AvatarModel& model,
                                           const DynamicsParams& dynamics, uint64_t seed,
                                           const analysis::ExpressionReader* reader = nullptr,
                                           bool arkitByName = false,
                                           std::vector<std::string>* notes = nullptr);
  AvatarDriver(AvatarDriver&&) noexcept;
  AvatarDriver& operator=(AvatarDriver&&) noexcept;
  ~AvatarDriver();

  bool supports(DriveMode mode) const;
  // Switches the drive (ignored when unsupported); the drive taking over starts from the pose
  // on screen.
  void setMode(DriveMode mode);
  DriveMode mode() const { return active_->mode(); }

  // The person's neutral shape in image pixels (any scale/position); replaces the estimate.
  void setPersonNeutral(const analysis::Shape68& neutralPx);
  // React instead of copying (reactor.h): in the mimic drive each observe() asks the reactor,
  // on the face's timestamp. Needs a person model and the mimic drive (the caller checks).
  void setReactor(Reactor reactor);
  const Reactor* reactor() const { return reactor_.get(); }

  // One analysed frame: its fit and (with a person model) its manifold reading. A face that is
  // not ok counts as lost.
  void observe(const analysis::FaceFit& face, const analysis::ExpressionReading& reading = {});
  // Interactive control: the disk point the user drags (mimic: through CMa; landmarks: the
  // person's shape synthesised there). Needs a reader; no head pose change.
  void observeDisk(cv::Point2f point);
  void observeLost();
  // Advances by dt seconds, or to the time nowUs (the first call steps by 0), and returns the pose.
  const AvatarPose& step(double dtSeconds);
  const AvatarPose& stepTo(int64_t nowUs);

  const AvatarPose& pose() const { return pose_; }
  int64_t lastStepUs() const { return lastStepUs_; }  // of stepTo(); -1 before the first
  std::span<const float> weights() const { return pose_.weights; }
  HeadRotation head() const { return pose_.head; }
  const std::string& expressionNote() const { return note_; }
  // How expressions reach this avatar: "landmark vertices", "ARKit names (default head)",
  // "emotion morphs" or "" (head pose only).
  const std::string& route() const { return route_; }
  const RetargetMap* retargetMap() const { return map_.get(); }
  void setNoise(bool on) { motion_->setNoise(on); }
  MotionModels& motion() { return motion_->models(); }

 private:
  AvatarDriver() = default;
  ExpressionDrive* find(DriveMode mode) const;

  // Shared by the drives (which hold references: these live on the heap, so moves keep them).
  std::unique_ptr<MarkerMotion> motion_;
  std::unique_ptr<ExpressionSolver> solver_;
  std::unique_ptr<RetargetMap> map_;
  std::vector<std::unique_ptr<ExpressionDrive>> drives_;
  ExpressionDrive* active_ = nullptr;
  HeadFollower head_;
  const analysis::ExpressionReader* reader_ = nullptr;
  std::unique_ptr<Reactor> reactor_;  // on the heap: pose_.reaction points into it
  bool lost_ = true;
  int64_t lastStepUs_ = -1;
  std::string note_, route_;
  AvatarPose pose_;
};

}  // namespace mimic::avatar
