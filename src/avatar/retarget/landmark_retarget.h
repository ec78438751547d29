// Landmark retargeting: blendshape weights of an avatar that reproduce 2D marker displacements.
//
// What it represents: for each morph channel, the frontal (orthographic, image axes: x right,
// y down) displacement of the avatar's 68 iBUG landmark vertices at full weight, in units of the
// avatar's inter-ocular distance — the same canonical frame and units as the motion models
// (motion_signals.h). Solving
//     min_w ||B w - d||^2 + lambda ||w||^2   subject to 0 <= w <= 1
// for the displacements d of the animated markers gives the weights that move the avatar's
// landmarks like the person's (projected coordinate descent on the normal equations, warm
// started from the previous solution, so consecutive frames converge in a few sweeps).
//
// Simplification (stated): this is a geometric transfer through the shared 68-marker layout,
// not the thesis's manifold-based retargeting (chapter 4.3), which needs an avatar expression
// manifold; it is what drives the avatar until that exists. It needs the avatar's landmark
// vertices (glTF extras "mimic_ibug68", or filled in from a sidecar or found automatically:
// avatar/retarget/correspondence.h).
// Cost: K^2 per sweep (K channels that move a landmark; 52 for the default head), no
// allocation after create(). Thread safety: solve() mutates the warm start; one owner.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "avatar/model/avatar_model.h"
#include "avatar/motion/motion_signals.h"
#include "core/error.h"

namespace mimic::avatar {

struct RetargetOptions {
  double lambda = 1e-3;  // ridge term (iod^2): keeps unconstrained channels at 0
  int sweeps = 12;       // coordinate-descent sweeps per solve
  double minChannelNorm = 1e-3;  // channels moving the landmarks less than this (iod) are unused
};

class LandmarkRetargeter {
 public:
  // Fails when the avatar records no landmark vertices or no channel moves them.
  static core::Result<LandmarkRetargeter> create(const AvatarModel& model,
                                                 const RetargetOptions& options = {});

  // Neutral landmark positions of the avatar in its canonical frame (iod, eye centres at
  // (-0.5, 0) and (0.5, 0)).
  const Shape68& neutral() const { return neutral_; }
  // Landmark displacement of channel `channel` at weight 1 (zero for unused channels).
  Eigen::Vector2d basis(int channel, int marker) const;
  int channelCount() const { return channelCount_; }
  // The landmark displacements at `weights` (model channels): B w. No allocation.
  void displacementOf(std::span<const float> weights, Shape68& out) const;
  const std::vector<int>& usedChannels() const { return used_; }

  // Weights (indexed like model.channels; out.size() == channelCount()) whose landmark
  // displacements best match `displacement` (per marker, canonical frame, iod).
  void solve(const Shape68& displacement, std::span<float> out);
  void resetWarmStart() { w_.setZero(); }

 private:
  LandmarkRetargeter() = default;
  RetargetOptions options_;
  int channelCount_ = 0;
  std::vector<int> used_;          // model channel index of each column of B
  Eigen::MatrixXd B_;              // 136 x K
  Eigen::MatrixXd G_;              // K x K: B^T B + lambda I
  Eigen::VectorXd w_, h_, d_;      // solution (warm start), B^T d, d
  Shape68 neutral_{};
};

}  // namespace mimic::avatar
