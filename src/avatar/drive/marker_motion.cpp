#include "avatar/drive/marker_motion.h"

#include "avatar/motion/motion_signals.h"

namespace mimic::avatar {
namespace {

constexpr double kNeutralStep = 0.002;  // iod per observation of the online median

}  // namespace

MarkerMotion::MarkerMotion(MotionModels motion, const Shape68& neutral)
    : motion_(std::move(motion)),
      neutral_(neutral),
      targets_(motion_.axisCount(), 0.0),
      markers_(kMarkers) {}

void MarkerMotion::setPersonNeutral(const analysis::Shape68& neutralPx) {
  const Shape68& s = neutralPx;
  const Similarity f = canonicalFrame(s);
  for (int i = 0; i < kMarkers; ++i) personNeutral_[i] = f.apply(s[i]);
  haveNeutral_ = fixedNeutral_ = true;
}

void MarkerMotion::targetShape(const analysis::Shape68& shapePx) {
  const Shape68& s = shapePx;
  const Similarity toCanonical = canonicalFrame(s);
  for (int i = 0; i < kMarkers; ++i) scratch_[i] = toCanonical.apply(s[i]);
  if (!haveNeutral_) {
    personNeutral_ = scratch_;
    haveNeutral_ = true;
  } else if (!fixedNeutral_) {
    for (int i = 0; i < kMarkers; ++i)
      for (int k = 0; k < 2; ++k) {
        const double diff = scratch_[i][k] - personNeutral_[i][k];
        personNeutral_[i][k] += diff > 0 ? kNeutralStep : diff < 0 ? -kNeutralStep : 0.0;
      }
  }
  for (int i = 0; i < kMarkers; ++i) scratch_[i] = neutral_[i] + (scratch_[i] - personNeutral_[i]);
  motion_.targetsFromShape(scratch_, targets_);
}

void MarkerMotion::targetWeights(const ExpressionSolver& solver, std::span<const float> weights) {
  // The avatar's landmarks at `weights`: neutral + sum_k w_k b_k (canonical, iod).
  solver.displacementOf(weights, displacement_);
  for (int i = 0; i < kMarkers; ++i) scratch_[i] = neutral_[i] + displacement_[i];
  motion_.targetsFromShape(scratch_, targets_);
}

void MarkerMotion::step(double dt, bool lost, ExpressionSolver* solver) {
  motion_.step(lost ? std::span<const double>{} : std::span<const double>(targets_), dt);
  if (!solver) return;
  motion_.markerPositions(markers_);
  for (int i = 0; i < kMarkers; ++i) displacement_[i] = markers_[i] - neutral_[i];
  solver->solve(displacement_);
}

}  // namespace mimic::avatar
