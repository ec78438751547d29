#include "avatar/drive/avatar_driver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "avatar/model/default_head.h"
#include "avatar/motion/landmark_track.h"

namespace mimic::avatar {
namespace {

constexpr float kDegToRad = 3.14159265f / 180.0f;
constexpr double kNeutralStep = 0.002;    // iod per observation of the online median
constexpr float kPoseMedianStep = 0.05f;  // degrees per observation
constexpr double kHeadTau = 0.1;          // s
constexpr double kRetargetRelaxTau = 0.3; // s, retarget drive with the face lost
constexpr size_t kMinArkitChannels = 10;  // ARKit-named channels for the name route

}  // namespace

const char* toString(DriveMode mode) {
  switch (mode) {
    case DriveMode::kMimic: return "mimic";
    case DriveMode::kRetarget: return "retarget";
    case DriveMode::kLandmarks: return "landmarks";
  }
  return "?";
}

core::Result<AvatarDriver> AvatarDriver::create(const AvatarModel& model,
                                                const DynamicsParams& dynamics, uint64_t seed,
                                                const analysis::ExpressionReader* reader,
                                                bool arkitByName) {
  auto motion = MotionModels::create(dynamics, seed);
  if (!motion) return std::unexpected(motion.error());
  // The model expressions are solved on: the avatar itself, or the default head (name route).
  auto retarget = LandmarkRetargeter::create(model);
  std::string note, route = retarget ? "landmark vertices" : "";
  std::vector<std::pair<int, int>> transfer;
  size_t solveChannels = model.channels.size();
  const bool haveLandmarks = retarget.has_value();
  if (!retarget || arkitByName) {
    if (!retarget) note = retarget.error().message;
    const AvatarModel head = toAvatarModel(buildDefaultHead());
    for (size_t h = 0; h < head.channels.size(); ++h)
      for (size_t a = 0; a < model.channels.size(); ++a)
        if (!head.channels[h].arkit.empty() && head.channels[h].arkit == model.channels[a].arkit)
          transfer.emplace_back(static_cast<int>(h), static_cast<int>(a));
    if (transfer.size() >= kMinArkitChannels) {
      retarget = LandmarkRetargeter::create(head);
      if (!retarget) return std::unexpected(retarget.error());
      solveChannels = head.channels.size();
      route = "ARKit names (default head)";
      note.clear();
      std::fprintf(stderr, "%s: %s; its ARKit-named morphs take the weights "
                   "solved on the default head by name (%zu channels)\n",
                   model.sourcePath.c_str(),
                   haveLandmarks ? "landmark vertices found automatically are not used for an ARKit avatar"
                                 : "no landmark vertices",
                   transfer.size());
    } else {
      transfer.clear();
    }
  }
  std::optional<LandmarkRetargeter> r;
  if (retarget) r.emplace(std::move(*retarget));
  AvatarDriver d(std::move(*motion), std::move(r), solveChannels, model.channels.size());
  d.note_ = note;
  d.route_ = route;
  d.transfer_ = std::move(transfer);
  d.neutral_ = dynamics.neutral;
  if (reader) {
    d.reader_ = reader;
    d.setPersonNeutral(reader->neutralShape());
    if (d.retarget_) {
      auto map = RetargetMap::build(reader->model(), reader->aam(), *d.retarget_);
      if (map) {
        d.map_ = std::make_unique<RetargetMap>(std::move(*map));
        d.mode_ = DriveMode::kMimic;
      } else {
        d.note_ = map.error().message + "; the avatar follows the landmarks";
      }
    } else if ((d.emotions_ = EmotionMorphs::create(model, reader->model().labels))) {
      d.mode_ = DriveMode::kMimic;
      d.route_ = "emotion morphs";
      std::fprintf(stderr, "%s: no landmark vertices or ARKit morphs; emotion morphs from the "
                   "reading's label: %s\n", model.sourcePath.c_str(),
                   d.emotions_->describe(model, reader->model().labels).c_str());
      d.note_.clear();
    } else {
      d.note_ += "; it has no ARKit-named morphs, and no morph named after a direction's label (" +
                 [&] {
                   std::string l;
                   for (const std::string& s : reader->model().labels) l += (l.empty() ? "" : ", ") + s;
                   return l;
                 }() + ")";
    }
  }
  if (!d.note_.empty() && d.route_.empty() && d.note_.find("follow the head pose") == std::string::npos)
    d.note_ += ": the avatar can only follow the head pose";
  return d;
}

AvatarDriver::AvatarDriver(MotionModels motion, std::optional<LandmarkRetargeter> retarget,
                           size_t solveChannels, size_t channels)
    : motion_(std::move(motion)),
      retarget_(std::move(retarget)),
      targets_(motion_.axisCount(), 0.0),
      target_(solveChannels, 0.0f),
      solved_(solveChannels, 0.0f),
      markers_(kMarkers) {
  pose_.weights.assign(channels, 0.0f);
}

bool AvatarDriver::supports(DriveMode mode) const {
  switch (mode) {
    case DriveMode::kLandmarks: return !emotions_;
    case DriveMode::kMimic: return map_ != nullptr || emotions_.has_value();
    case DriveMode::kRetarget: return map_ != nullptr;
  }
  return false;
}

void AvatarDriver::setMode(DriveMode mode) {
  if (!supports(mode) || mode == mode_) return;
  mode_ = mode;
  // The motion models take over from the pose shown (no jump): their state is reset to the
  // displayed weights' landmark displacements when entering a motion-model drive.
  if (mode_ != DriveMode::kRetarget && retarget_) {
    std::copy(solved_.begin(), solved_.end(), target_.begin());
    setWeightTargets();
    motion_.reset(targets_);
  }
}

void AvatarDriver::publish() {
  if (transfer_.empty()) {
    std::copy(solved_.begin(), solved_.end(), pose_.weights.begin());
    return;
  }
  for (const auto& [from, to] : transfer_) pose_.weights[static_cast<size_t>(to)] = solved_[static_cast<size_t>(from)];
}

void AvatarDriver::setPersonNeutral(const analysis::Shape68& neutralPx) {
  const Shape68 s = neutralPx;
  const Similarity f = canonicalFrame(s);
  for (int i = 0; i < kMarkers; ++i) personNeutral_[i] = f.apply(s[i]);
  haveNeutral_ = fixedNeutral_ = true;
}

void AvatarDriver::setShapeTargets(const analysis::Shape68& shapePx) {
  const Shape68 s = shapePx;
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
  lost_ = false;
}

void AvatarDriver::setWeightTargets() {
  // The avatar's landmarks at weights target_: neutral + sum_k w_k b_k (canonical, iod).
  retarget_->displacementOf(target_, displacement_);
  for (int i = 0; i < kMarkers; ++i) scratch_[i] = neutral_[i] + displacement_[i];
  motion_.targetsFromShape(scratch_, targets_);
  lost_ = false;
}

void AvatarDriver::observePose(const analysis::FaceFit& face) {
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

void AvatarDriver::observe(const analysis::FaceFit& face, const analysis::ExpressionReading& reading) {
  if (!face.ok()) return observeLost();
  observePose(face);
  switch (mode_) {
    case DriveMode::kLandmarks:
      setShapeTargets(face.landmarksPx);
      break;
    case DriveMode::kMimic:
      // A tracked face without a reading (e.g. its appearance could not be computed) keeps the
      // previous target.
      if (emotions_) {
        emotions_->setTarget(reading.valid ? reading.nearestDirection : -1, reading.radius);
      } else if (reading.valid) {
        map_->atDisk(reading.point.x, reading.point.y, target_);
        setWeightTargets();
      }
      break;
    case DriveMode::kRetarget:
      if (face.appearance.size() == reader_->model().corpus.rows()) {
        map_->apply(face.appearance, target_);
        std::copy(target_.begin(), target_.end(), solved_.begin());
        lost_ = false;
      }
      break;
  }
}

void AvatarDriver::observeDisk(cv::Point2f point) {
  if (!reader_) return;
  if (map_ && retarget_) {
    map_->atDisk(point.x, point.y, target_);
    setWeightTargets();
  } else {
    setShapeTargets(reader_->shapeAt(point));
  }
}

void AvatarDriver::observeLost() {
  lost_ = true;
  if (emotions_) emotions_->setTarget(-1, 0);
}

void AvatarDriver::stepHead(double dt) {
  // Towards the pose relative to its median (the person's rest pose), or back to straight ahead
  // when the face is lost. FaceFit's pose is in the renderer's convention already (checked in
  // avatar_driver_test by rendering the avatar at known rotations).
  const float a = static_cast<float>(1.0 - std::exp(-dt / kHeadTau));
  const float yaw = lost_ ? 0.0f : (yawRaw_ - yawMedian_) * kDegToRad;
  const float pitch = lost_ ? 0.0f : (pitchRaw_ - pitchMedian_) * kDegToRad;
  const float roll = lost_ ? 0.0f : rollRaw_ * kDegToRad;
  HeadRotation& head = pose_.head;
  head.yawRad += a * (yaw - head.yawRad);
  head.pitchRad += a * (pitch - head.pitchRad);
  head.rollRad += a * (roll - head.rollRad);
}

void AvatarDriver::step(double dt) {
  dt = std::max(0.0, dt);
  if (emotions_) {
    emotions_->step(dt, pose_.weights);
  } else if (mode_ == DriveMode::kRetarget) {
    if (lost_) {
      const float keep = static_cast<float>(std::exp(-dt / kRetargetRelaxTau));
      for (float& w : solved_) w *= keep;
    }
    publish();
  } else {
    motion_.step(lost_ ? std::span<const double>{} : std::span<const double>(targets_), dt);
    if (retarget_) {
      motion_.markerPositions(markers_);
      for (int i = 0; i < kMarkers; ++i) displacement_[i] = markers_[i] - neutral_[i];
      retarget_->solve(displacement_, solved_);
      publish();
    }
  }
  stepHead(dt);
}

}  // namespace mimic::avatar
