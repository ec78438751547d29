#include "avatar/drive/avatar_driver.h"

#include <algorithm>

#include "avatar/drive/emotion_drive.h"
#include "avatar/drive/landmark_drive.h"
#include "avatar/drive/mimic_drive.h"
#include "avatar/drive/retarget_drive.h"

namespace mimic::avatar {

const char* toString(DriveMode mode) {
  switch (mode) {
    case DriveMode::kMimic: return "mimic";
    case DriveMode::kRetarget: return "retarget";
    case DriveMode::kLandmarks: return "landmarks";
  }
  return "?";
}

AvatarDriver::AvatarDriver(AvatarDriver&&) noexcept = default;
AvatarDriver& AvatarDriver::operator=(AvatarDriver&&) noexcept = default;
AvatarDriver::~AvatarDriver() = default;

core::Result<AvatarDriver> AvatarDriver::create(const AvatarModel& model,
                                                const DynamicsParams& dynamics, uint64_t seed,
                                                const analysis::ExpressionReader* reader,
                                                bool arkitByName,
                                                std::vector<std::string>* notes) {
  auto models = MotionModels::create(dynamics, seed);
  if (!models) return std::unexpected(models.error());
  auto solver = ExpressionSolver::create(model, arkitByName);
  if (!solver) return std::unexpected(solver.error());
  if (notes && !solver->message.empty()) notes->push_back(solver->message);

  AvatarDriver d;
  d.motion_ = std::make_unique<MarkerMotion>(std::move(*models), dynamics.neutral);
  if (solver->solver) {
    d.solver_ = std::make_unique<ExpressionSolver>(std::move(*solver->solver));
    d.route_ = d.solver_->route();
  }
  d.note_ = solver->note;
  d.reader_ = reader;
  d.pose_.weights.assign(model.channels.size(), 0.0f);
  std::optional<EmotionMorphs> emotions;
  bool emotion = false;
  if (reader) {
    d.motion_->setPersonNeutral(reader->neutralShape());
    if (d.solver_) {
      auto map = RetargetMap::build(reader->model(), reader->aam(), d.solver_->retargeter());
      if (map) {
        d.map_ = std::make_unique<RetargetMap>(std::move(*map));
        d.drives_.push_back(std::make_unique<MimicDrive>(*d.motion_, *d.solver_, *d.map_));
        d.drives_.push_back(std::make_unique<RetargetDrive>(*d.solver_, *d.map_,
                                                            reader->model().corpus.rows()));
      } else {
        d.note_ = map.error().message + "; the avatar follows the landmarks";
      }
    } else if ((emotions = EmotionMorphs::create(model, reader->model().labels))) {
      d.route_ = "emotion morphs";
      if (notes)
        notes->push_back(model.sourcePath + ": no landmark vertices or ARKit morphs; emotion "
                         "morphs from the reading's label: " +
                         emotions->describe(model, reader->model().labels));
      d.drives_.push_back(std::make_unique<EmotionDrive>(std::move(*emotions)));
      emotion = true;
      d.note_.clear();
    } else {
      std::string labels;
      for (const std::string& s : reader->model().labels) labels += (labels.empty() ? "" : ", ") + s;
      d.note_ += "; it has no ARKit-named morphs, and no morph named after a direction's label (" +
                 labels + ")";
    }
  }
  // The landmark drive exists wherever the emotion drive does not (the fallback of the others).
  if (!emotion)
    d.drives_.push_back(std::make_unique<LandmarkDrive>(*d.motion_, d.solver_.get(), reader));
  d.active_ = d.drives_.front().get();
  d.pose_.drive = d.active_->mode();
  if (!d.note_.empty() && d.route_.empty() &&
      d.note_.find("follow the head pose") == std::string::npos)
    d.note_ += ": the avatar can only follow the head pose";
  return d;
}

ExpressionDrive* AvatarDriver::find(DriveMode mode) const {
  for (const auto& drive : drives_)
    if (drive->mode() == mode) return drive.get();
  return nullptr;
}

bool AvatarDriver::supports(DriveMode mode) const { return find(mode) != nullptr; }

void AvatarDriver::setMode(DriveMode mode) {
  ExpressionDrive* next = find(mode);
  if (!next || next == active_) return;
  active_ = next;
  pose_.drive = mode;
  pose_.reaction = {};
  if (active_->enter()) lost_ = false;
}

void AvatarDriver::setPersonNeutral(const analysis::Shape68& neutralPx) {
  motion_->setPersonNeutral(neutralPx);
}

void AvatarDriver::setReactor(Reactor reactor) {
  reactor_ = std::make_unique<Reactor>(std::move(reactor));
  pose_.react = true;
  pose_.reaction = {};
}

void AvatarDriver::observe(const analysis::FaceFit& face, const analysis::ExpressionReading& reading) {
  const bool react = reactor_ && active_->mode() == DriveMode::kMimic;
  if (react) {
    // A face not tracked is no evidence for a condition (its onset is broken).
    const ReactDecision& d =
        reactor_->decide(face.ok() ? reading : analysis::ExpressionReading{}, face.timestampUs);
    pose_.reaction = face.ok() ? reactor_->reaction() : std::string_view{};
    if (face.ok() && d.kind == ReactDecision::Kind::kPoint) {
      head_.observe(face.headPose);
      if (active_->observeDisk(d.point)) lost_ = false;
      return;
    }
  }
  if (!face.ok()) return observeLost();
  head_.observe(face.headPose);
  if (active_->observe(face, reading)) lost_ = false;
}

void AvatarDriver::observeDisk(cv::Point2f point) {
  if (!reader_) return;
  if (active_->observeDisk(point)) lost_ = false;
}

void AvatarDriver::observeLost() {
  lost_ = true;
  active_->observeLost();
}

const AvatarPose& AvatarDriver::step(double dt) {
  dt = std::max(0.0, dt);
  active_->step(dt, lost_, pose_.weights);
  head_.step(dt, lost_);
  pose_.head = head_.head();
  pose_.timestampUs += static_cast<int64_t>(dt * 1e6 + 0.5);
  return pose_;
}

const AvatarPose& AvatarDriver::stepTo(int64_t nowUs) {
  const double dt = lastStepUs_ < 0 ? 0.0 : std::max<int64_t>(0, nowUs - lastStepUs_) / 1e6;
  lastStepUs_ = nowUs;
  step(dt);
  pose_.timestampUs = nowUs;
  return pose_;
}

}  // namespace mimic::avatar
