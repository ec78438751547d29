#include "avatar/retarget/landmark_retarget.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "avatar/motion/motion_signals.h"

namespace mimic::avatar {
namespace {

// Frontal projection in image axes (x right, y down) of a model-space point.
Eigen::Vector2d frontal(const std::array<float, 3>& p) { return {p[0], -p[1]}; }

}  // namespace

core::Result<LandmarkRetargeter> LandmarkRetargeter::create(const AvatarModel& model,
                                                            const RetargetOptions& options) {
  if (model.landmarks.size() != static_cast<size_t>(kMarkers))
    return core::fail(model.sourcePath + ": the avatar records no 68 landmark vertices "
                      "(glTF extras mimic_ibug68); it can only follow the head pose");
  LandmarkRetargeter r;
  r.options_ = options;
  r.channelCount_ = static_cast<int>(model.channels.size());
  Shape68 rest{};
  for (int i = 0; i < kMarkers; ++i) rest[i] = frontal(model.worldPosition(model.landmarks[i]));
  const Similarity toCanonical = canonicalFrame(rest);
  for (int i = 0; i < kMarkers; ++i) r.neutral_[i] = toCanonical.apply(rest[i]);

  // Full-weight landmark displacement of every channel, in the canonical frame.
  Eigen::MatrixXd all = Eigen::MatrixXd::Zero(2 * kMarkers, r.channelCount_);
  for (int i = 0; i < kMarkers; ++i) {
    const VertexRef& v = model.landmarks[i];
    const Primitive& prim = model.meshes.at(v.mesh).primitives.at(v.primitive);
    const Node* node = model.nodeOfMesh(v.mesh);
    const std::array<float, 3> local = {prim.positions[3 * v.vertex], prim.positions[3 * v.vertex + 1],
                                        prim.positions[3 * v.vertex + 2]};
    for (const MorphTarget& t : prim.targets) {
      if (t.channel < 0 || t.positionDelta.size() < 3 * (v.vertex + 1)) continue;
      std::array<float, 3> moved = local;
      for (int k = 0; k < 3; ++k) moved[k] += t.positionDelta[3 * v.vertex + k];
      const std::array<float, 3> a = node ? transformPoint(node->world, local) : local;
      const std::array<float, 3> b = node ? transformPoint(node->world, moved) : moved;
      const Eigen::Vector2d delta = toCanonical.sR * (frontal(b) - frontal(a));
      all(2 * i, t.channel) += delta.x();
      all(2 * i + 1, t.channel) += delta.y();
    }
  }
  for (int c = 0; c < r.channelCount_; ++c)
    if (all.col(c).norm() >= options.minChannelNorm) r.used_.push_back(c);
  if (r.used_.empty())
    return core::fail(model.sourcePath + ": no morph target moves the avatar's landmarks");
  const int k = static_cast<int>(r.used_.size());
  r.B_.resize(2 * kMarkers, k);
  for (int j = 0; j < k; ++j) r.B_.col(j) = all.col(r.used_[j]);
  r.G_ = r.B_.transpose() * r.B_;
  r.G_.diagonal().array() += options.lambda;
  r.w_ = Eigen::VectorXd::Zero(k);
  r.h_ = Eigen::VectorXd::Zero(k);
  r.d_ = Eigen::VectorXd::Zero(2 * kMarkers);
  return r;
}

Eigen::Vector2d LandmarkRetargeter::basis(int channel, int marker) const {
  for (size_t j = 0; j < used_.size(); ++j)
    if (used_[j] == channel) return {B_(2 * marker, j), B_(2 * marker + 1, j)};
  return Eigen::Vector2d::Zero();
}

void LandmarkRetargeter::displacementOf(std::span<const float> weights, Shape68& out) const {
  for (int i = 0; i < kMarkers; ++i) out[i].setZero();
  for (size_t j = 0; j < used_.size(); ++j) {
    const double w = weights[static_cast<size_t>(used_[j])];
    if (w == 0) continue;
    for (int i = 0; i < kMarkers; ++i) {
      out[i].x() += w * B_(2 * i, static_cast<Eigen::Index>(j));
      out[i].y() += w * B_(2 * i + 1, static_cast<Eigen::Index>(j));
    }
  }
}

void LandmarkRetargeter::solve(const Shape68& displacement, std::span<float> out) {
  for (int i = 0; i < kMarkers; ++i) {
    d_[2 * i] = displacement[i].x();
    d_[2 * i + 1] = displacement[i].y();
  }
  h_.noalias() = B_.transpose() * d_;
  const int k = static_cast<int>(used_.size());
  for (int sweep = 0; sweep < options_.sweeps; ++sweep) {
    for (int j = 0; j < k; ++j) {
      const double gradient = G_.col(j).dot(w_) - h_[j];  // G symmetric
      w_[j] = std::clamp(w_[j] - gradient / G_(j, j), 0.0, 1.0);
    }
  }
  std::fill(out.begin(), out.end(), 0.0f);
  for (int j = 0; j < k; ++j)
    if (used_[j] < static_cast<int>(out.size())) out[used_[j]] = static_cast<float>(w_[j]);
}

}  // namespace mimic::avatar
