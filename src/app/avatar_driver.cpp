#include "app/avatar_driver.h"

#include <algorithm>
#include <cmath>

#include "avatar/motion/motion_signals.h"

namespace mimic::app {
namespace {

constexpr float kDegToRad = 3.14159265f / 180.0f;
constexpr double kNeutralStep = 0.002;  // iod per observation of the online median
constexpr float kPoseMedianStep = 0.05f;  // degrees per observation
constexpr double kHeadTau = 0.1;          // s

avatar::Shape68 toShape(const analysis::Landmarks& px) {
  avatar::Shape68 s{};
  for (int i = 0; i < avatar::kMarkers; ++i) s[i] = {px[i].x, px[i].y};
  return s;
}

}  // namespace

core::Result<AvatarDriver> AvatarDriver::create(const avatar::AvatarModel& model,
                                                const avatar::DynamicsParams& dynamics,
                                                uint64_t seed) {
  auto motion = avatar::MotionModels::create(dynamics, seed);
  if (!motion) return std::unexpected(motion.error());
  auto retarget = avatar::LandmarkRetargeter::create(model);
  std::string note;
  std::optional<avatar::LandmarkRetargeter> r;
  if (retarget) r.emplace(std::move(*retarget));
  else note = retarget.error().message;
  AvatarDriver d(std::move(*motion), std::move(r), model.channels.size(), note);
  d.neutral_ = dynamics.neutral;
  return d;
}

AvatarDriver::AvatarDriver(avatar::MotionModels motion,
                           std::optional<avatar::LandmarkRetargeter> retarget, size_t channels,
                           std::string note)
    : motion_(std::move(motion)),
      retarget_(std::move(retarget)),
      note_(std::move(note)),
      targets_(motion_.axisCount(), 0.0),
      weights_(channels, 0.0f),
      markers_(avatar::kMarkers) {}

void AvatarDriver::setPersonNeutral(const analysis::Landmarks& neutralPx) {
  const avatar::Shape68 s = toShape(neutralPx);
  const avatar::Similarity f = avatar::canonicalFrame(s);
  for (int i = 0; i < avatar::kMarkers; ++i) personNeutral_[i] = f.apply(s[i]);
  haveNeutral_ = fixedNeutral_ = true;
}

void AvatarDriver::setTargets(const analysis::Landmarks& shapePx) {
  const avatar::Shape68 s = toShape(shapePx);
  toCanonical_ = avatar::canonicalFrame(s);
  for (int i = 0; i < avatar::kMarkers; ++i) scratch_[i] = toCanonical_.apply(s[i]);
  if (!haveNeutral_) {
    personNeutral_ = scratch_;
    haveNeutral_ = true;
  } else if (!fixedNeutral_) {
    for (int i = 0; i < avatar::kMarkers; ++i)
      for (int k = 0; k < 2; ++k) {
        const double diff = scratch_[i][k] - personNeutral_[i][k];
        personNeutral_[i][k] += diff > 0 ? kNeutralStep : diff < 0 ? -kNeutralStep : 0.0;
      }
  }
  for (int i = 0; i < avatar::kMarkers; ++i) scratch_[i] = neutral_[i] + (scratch_[i] - personNeutral_[i]);
  motion_.targetsFromShape(scratch_, targets_);
  lost_ = false;
}

void AvatarDriver::observe(const analysis::FaceFit& face) {
  if (!face.ok()) return observeLost();
  setTargets(face.landmarksPx);
  yawRaw_ = face.headPose.yawDeg;
  pitchRaw_ = face.headPose.pitchDeg;
  rollRaw_ = face.headPose.rollDeg;
  if (!havePose_) {
    yawMedian_ = yawRaw_;
    pitchMedian_ = pitchRaw_;
    havePose_ = true;
  } else {
    yawMedian_ += yawRaw_ > yawMedian_ ? kPoseMedianStep : -kPoseMedianStep;
    pitchMedian_ += pitchRaw_ > pitchMedian_ ? kPoseMedianStep : -kPoseMedianStep;
  }
}

void AvatarDriver::observeShape(const analysis::Landmarks& shapePx) { setTargets(shapePx); }

void AvatarDriver::observeLost() { lost_ = true; }

void AvatarDriver::step(double dt) {
  dt = std::max(0.0, dt);
  motion_.step(lost_ ? std::span<const double>{} : std::span<const double>(targets_), dt);
  if (retarget_) {
    motion_.markerPositions(markers_);
    for (int i = 0; i < avatar::kMarkers; ++i) displacement_[i] = markers_[i] - neutral_[i];
    retarget_->solve(displacement_, weights_);
  }
  // Head: towards the pose relative to its median (the person's rest pose), or back to
  // straight ahead when the face is lost.
  const float a = static_cast<float>(1.0 - std::exp(-dt / kHeadTau));
  // FaceFit's pose is in the renderer's convention already (checked in avatar_driver_test by
  // rendering the avatar at known rotations).
  const float yaw = lost_ ? 0.0f : (yawRaw_ - yawMedian_) * kDegToRad;
  const float pitch = lost_ ? 0.0f : (pitchRaw_ - pitchMedian_) * kDegToRad;
  const float roll = lost_ ? 0.0f : rollRaw_ * kDegToRad;
  head_.yawRad += a * (yaw - head_.yawRad);
  head_.pitchRad += a * (pitch - head_.pitchRad);
  head_.rollRad += a * (roll - head_.rollRad);
}

}  // namespace mimic::app
