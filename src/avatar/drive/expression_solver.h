// From the 68 markers' displacements to an avatar's morph weights: the landmark solve, and for
// ARKit avatars without landmarks of their own the transfer by name (issue 11 item 3).
//
// Which model the weights are solved on, in this order:
//   - the avatar's own 68 landmark vertices (stored in the file as on the default head, or from
//     a sidecar, or found automatically on a render: avatar/retarget/correspondence.h, filled in
//     before the solver is created): solved on the avatar itself ("landmark vertices");
//   - ARKit-named morphs (Ready Player Me, facecap) without landmarks, or whose landmarks were
//     found automatically (arkitByName): solved on the generated default head and its weights go
//     to the avatar's channels of the same ARKit name, as "perfect sync" avatars are driven
//     ("ARKit names (default head)"). Why not the found landmarks for those: on franck.webm's
//     laughs the landmark route follows Franck's landmarks closer on the avatar's own vertices
//     (RMS mouth error 0.070 vs 0.108 IOD on RPM, 0.056 vs 0.087 on facecap), but that is the
//     quantity it minimises, and its poses come out lopsided (RPM: mouthUpperUpLeft 0.92 vs Right
//     0.23, the mouth opened by viseme_aa instead of jawOpen) where the name route gives the
//     symmetric open laugh Franck shows; a sidecar written by hand is trusted and takes the
//     landmark route;
//   - otherwise no solver: note() says why (the rig then tries emotion morphs, else only the head
//     turns).
// The solved weights (solveChannels() of them, on the model solved on) are the state the drives
// share: a drive that takes over starts from them (avatar_driver.h).
// Thread safety: none; one owner. No allocation after create().
#pragma once

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "avatar/model/avatar_model.h"
#include "avatar/retarget/landmark_retarget.h"

namespace mimic::avatar {

class ExpressionSolver {
 public:
  struct Created;
  // The solver for `model` (see above), or none with the reason. Fails only when the default
  // head itself cannot be solved on (a broken build).
  static core::Result<Created> create(const AvatarModel& model, bool arkitByName);

  // "landmark vertices" or "ARKit names (default head)".
  const std::string& route() const { return route_; }
  size_t solveChannels() const { return solved_.size(); }
  LandmarkRetargeter& retargeter() { return retarget_; }
  const LandmarkRetargeter& retargeter() const { return retarget_; }

  // The weights solved last (on the model solved on); drives that compute weights directly (the
  // retarget drive) write them here.
  std::span<float> solved() { return solved_; }
  std::span<const float> solved() const { return solved_; }
  // Solves the weights whose landmark displacements match `displacement` (canonical frame, iod).
  void solve(const Shape68& displacement) { retarget_.solve(displacement, solved_); }
  // The landmark displacements of the weights `weights` (model solved on): B w.
  void displacementOf(std::span<const float> weights, Shape68& out) const {
    retarget_.displacementOf(weights, out);
  }
  // solved() -> the avatar's channels (through the ARKit names on the name route).
  void publish(std::span<float> avatarWeights) const;

 private:
  ExpressionSolver(LandmarkRetargeter retarget, std::string route,
                   std::vector<std::pair<int, int>> transfer, size_t solveChannels);
  LandmarkRetargeter retarget_;
  std::string route_;
  std::vector<std::pair<int, int>> transfer_;  // (default-head channel, avatar channel)
  std::vector<float> solved_;
};

struct ExpressionSolver::Created {
  std::optional<ExpressionSolver> solver;
  std::string note;     // why there is no solver ("" with one)
  std::string message;  // the name route's one line for the log ("" otherwise)
};

}  // namespace mimic::avatar
