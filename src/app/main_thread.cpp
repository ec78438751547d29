#include "app/main_thread.h"

#include <cstdio>
#include <spdlog/spdlog.h>

#include "app/outputs/sinks.h"
#include "app/person_dynamics.h"
#include "core/clock.h"
#include "render/gl/landmark_finder.h"

namespace mimic::app {
namespace {

// The avatar rig with this build's shipped dynamics and the GL landmark finder (render/gl).
avatar::RigServices rigServices() {
  avatar::RigServices services;
  services.shippedDynamicsPath = shippedDynamicsPath();
  services.finder = render::glLandmarkFinder();
  return services;
}

}  // namespace

core::Result<void> MainThread::open() {
  if (options_.avatar) {
    auto rig = avatar::buildAvatarRig(options_.spec, reader_, rigServices());
    if (!rig) return std::unexpected(rig.error());
    for (const avatar::RigNote& note : rig->notes) {
      if (note.level == avatar::RigNote::Level::kWarning) spdlog::warn("{}", note.text);
      else std::fprintf(stderr, "%s\n", note.text.c_str());
    }
    rig_.emplace(std::move(*rig));
    if (trace_) trace_->setAvatarChannels(rig_->channelNames);
  }
  if (rig_ && options_.outputs.any()) {
    auto sinks = makeSinks(options_.outputs);
    if (!sinks) return std::unexpected(sinks.error());
    sinks_ = std::move(*sinks);
    arkit_.emplace(rig_->model.channels);
    if (const auto& missing = arkit_->missing(); !missing.empty())
      spdlog::warn("outputs: the avatar has no morph for {} of the 52 ARKit blendshapes (sent as "
                   "0{}{})",
                   missing.size(), missing.size() < 52 ? ", e.g. " : "",
                   missing.size() < 52 ? missing.front() : "");
  }
  if (options_.draw) {
    // The read layout draws no avatar (a rig it has only feeds the sinks).
    const bool drawAvatar = rig_ && options_.view.layout != render::ViewLayout::kRead;
    auto created = Presenter::create(options_.view, reader_, drawAvatar ? &rig_->model : nullptr);
    if (!created) return std::unexpected(created.error());
    presenter_ = std::move(*created);
  }
  return {};
}

void MainThread::applyCommands() {
  if (!presenter_) return;
  presenter_->pollInput();
  commands_.clear();
  presenter_->takeCommands(commands_);
  for (const ViewCommand& c : commands_) {
    switch (c.kind) {
      case ViewCommand::Kind::kTracker:
        trackerEnabled_.store(c.on, std::memory_order_relaxed);
        break;
      case ViewCommand::Kind::kFollow:
        follow_ = c.on && reader_ ? std::optional<cv::Point2f>(c.point) : std::nullopt;
        break;
      case ViewCommand::Kind::kNoise:
        if (rig_) rig_->driver.setNoise(c.on);
        break;
      case ViewCommand::Kind::kSwitchDrive:
        if (rig_) {
          avatar::AvatarDriver& d = rig_->driver;
          d.setMode(d.mode() == avatar::DriveMode::kRetarget ? avatar::DriveMode::kMimic
                                                              : avatar::DriveMode::kRetarget);
        }
        break;
    }
  }
}

core::Result<void> MainThread::frame(AnalysedFrame& item, double fps, int64_t& displayedUs,
                                     int64_t& latencyUs) {
  const int64_t t0 = core::monotonicNowUs();
  applyCommands();
  const avatar::AvatarPose* pose = nullptr;
  if (rig_) {
    avatar::AvatarDriver& driver = rig_->driver;
    if (follow_) driver.observeDisk(*follow_);
    else driver.observe(item.face, item.reading);
    // Headless, the frames' clock (deterministic replays); in a window, the monotonic clock.
    pose = &driver.stepTo(options_.view.window ? t0 : item.frame->timestampUs);
    lastPose_ = pose;
  }
  if (presenter_) {
    if (auto shown = presenter_->present(*item.frame, item.face, item.reading, pose, fps,
                                         lastLatencyMs_);
        !shown)
      return shown;
  }
  if (pose && !sinks_.empty()) {
    SinkFrame out;
    out.seq = item.frame->seq;
    out.timestampUs = item.frame->timestampUs;
    out.pose = pose;
    out.arkit = arkit_->fill(*pose);
    if (reader_) {
      out.reading = &item.reading;
      if (item.reading.valid) out.label = reader_->label(item.reading.nearestDirection);
    }
    for (const auto& sink : sinks_)
      if (auto sent = sink->write(out); !sent) return sent;
  }
  displayedUs = core::monotonicNowUs();
  item.timings.set("render", displayedUs - t0);
  // A camera's stamp is on the monotonic clock; a file's media time is not: its frames count
  // from when the source handed them out.
  const int64_t glassUs = options_.live ? item.frame->timestampUs : item.frame->arrivalUs;
  latencyUs = displayedUs - glassUs;
  lastLatencyMs_ = latencyUs / 1000.0;
  if (trace_) {
    const TraceWriter::Times times{item.frame->timestampUs, item.frame->arrivalUs,
                                   item.analysedUs, displayedUs, latencyUs};
    if (reader_) {
      const analysis::ExpressionReading& r = item.reading;
      TraceWriter::Manifold m{r.valid, r.point.x, r.point.y, r.radius, r.error,
                              r.nearestDirection, reader_->label(r.nearestDirection)};
      trace_->write(item.face, item.timings, &m, pose, &times);
    } else {
      trace_->write(item.face, item.timings, nullptr, pose, &times);
    }
  }
  return {};
}

core::Result<void> MainThread::finish() {
  core::Result<void> result;
  for (const auto& sink : sinks_)
    if (auto done = sink->finish(); !done && result) result = std::unexpected(done.error());
  if (presenter_)
    if (auto done = presenter_->finish(); !done && result) result = std::unexpected(done.error());
  return result;
}

core::Result<void> MainThread::idle(int64_t nowUs) {
  if (!rig_ || !presenter_ || !presenter_->hasView()) return {};
  avatar::AvatarDriver& driver = rig_->driver;
  if (driver.lastStepUs() < 0 || nowUs <= driver.lastStepUs()) return {};
  return presenter_->refresh(driver.stepTo(nowUs));
}

}  // namespace mimic::app
