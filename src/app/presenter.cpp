#include "app/presenter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>


namespace mimic::app {
namespace {

constexpr size_t kTrailLength = 30;  // about a second of video

}  // namespace

Presenter::Presenter(const PresenterOptions& options, const analysis::ExpressionReader* reader)
    : options_(options),
      reader_(reader),
      composer_(options.viewSize, options.layout),
      controller_(composer_.manifoldRect(), reader != nullptr) {}

Presenter::~Presenter() {
  // GL objects before their context.
  if (gl_) gl_->makeCurrent();
  renderer_.reset();
  gl_.reset();
}

core::Result<std::unique_ptr<Presenter>> Presenter::create(
    const PresenterOptions& options, const analysis::ExpressionReader* reader,
    const avatar::AvatarModel* avatar) {
  std::unique_ptr<Presenter> p(new Presenter(options, reader));
  if (reader) {
    for (size_t i = 0; i < reader->directionAngles().size(); ++i) {
      const std::string& label = reader->label(static_cast<int>(i));
      p->disk_.directions.push_back(
          {reader->directionAngles()[i], label.empty() ? "d" + std::to_string(i) : label});
    }
  }
  if (avatar && options.layout == render::ViewLayout::kImitate) {
    auto gl = render::GlContext::createHidden();
    if (!gl) {
      spdlog::warn("avatar panel disabled: {}", gl.error().message);
    } else {
      p->gl_ = std::move(*gl);
      auto renderer = render::AvatarRenderer::create(*avatar, p->composer_.avatarRect().size());
      if (!renderer) {
        spdlog::warn("avatar panel disabled: {}", renderer.error().message);
      } else {
        p->renderer_ = std::move(*renderer);
        std::fprintf(stderr, "avatar renderer: %s\n", p->renderer_->describe().c_str());
      }
    }
  }
  if (!options.outPath.empty()) {
    auto video = render::openVideoFileSink(options.outPath, options.codec, options.fps, options.viewSize);
    if (!video) return std::unexpected(video.error());
    p->video_ = std::move(*video);
  }
  if (options.window) {
    auto window = render::openWindowSink(options.title, options.viewSize);
    if (!window) return std::unexpected(window.error());
    p->window_ = std::move(*window);
  }
  return p;
}

void Presenter::pollInput() {
  if (!window_) return;
  events_.clear();
  window_->takeEvents(events_);
  for (const render::InputEvent& e : events_) controller_.handle(e);
}

void Presenter::updateManifold(const analysis::ExpressionReading& reading) {
  const bool control = controller_.mode() == ControlMode::kControl;
  disk_.dragging = controller_.dragging();
  if (control) {
    disk_.hasPoint = true;
    disk_.point = controller_.controlPoint();
    const float radius = std::hypot(disk_.point.x, disk_.point.y);
    int nearest = -1;
    float best = 1e9f;
    for (size_t i = 0; i < disk_.directions.size() && radius > 1e-3f; ++i) {
      const float a = std::atan2(disk_.point.y, disk_.point.x);
      const float d = std::abs(std::remainder(a - disk_.directions[i].angleRad, 6.2831853f));
      if (d < best) { best = d; nearest = static_cast<int>(i); }
    }
    disk_.nearestDirection = nearest;
    char caption[96];
    std::snprintf(caption, sizeof caption, "control: %s %.0f%%",
                  nearest >= 0 ? disk_.directions[nearest].label.c_str() : "neutral", radius * 100);
    disk_.caption = caption;
  } else if (reading.valid) {
    disk_.hasPoint = true;
    disk_.point = reading.point;
    disk_.nearestDirection = reading.nearestDirection;
    disk_.trail.push_back(reading.point);
    if (disk_.trail.size() > kTrailLength) disk_.trail.erase(disk_.trail.begin());
    char caption[128];
    std::snprintf(caption, sizeof caption, "%s %.0f%%   error %.1f",
                  reading.nearestDirection >= 0
                      ? disk_.directions[reading.nearestDirection].label.c_str() : "neutral",
                  reading.radius * 100, reading.error);
    disk_.caption = caption;
  } else {
    disk_.hasPoint = false;
    disk_.nearestDirection = -1;
    disk_.caption = "no face";
  }
}

core::Result<void> Presenter::present(const capture::Frame& frame,
                                      const analysis::FaceFit& face,
                                      const analysis::ExpressionReading& reading,
                                      const avatar::AvatarPose* pose, double fps,
                                      double latencyMs) {
  const bool control = controller_.mode() == ControlMode::kControl && reader_;
  if (pose && renderer_ && controller_.toggles().avatar) {
    gl_->makeCurrent();  // the window sink makes its own context current when it shows
    renderer_->render(pose->weights, pose->head, avatarImage_);
  }
  if (reader_) updateManifold(reading);
  if (control && controller_.controlRevision() != faceRevision_) {
    const cv::Size size = composer_.faceInsetRect().size();
    faceGrey_ = reader_->synthesizeAt(controller_.controlPoint(), size);
    cv::cvtColor(faceGrey_, faceInset_, cv::COLOR_GRAY2BGR);
    faceRevision_ = controller_.controlRevision();
  }
  render::ViewInput in;
  in.cameraBgr = &frame.bgr;
  in.face = &face;
  in.avatarBgr = renderer_ ? &avatarImage_ : nullptr;
  in.manifold = &disk_;
  in.hud = {fps, latencyMs, options_.source};
  // The tracker in use and its state: "aam: tracking", "dlib: lost", "aam: not converged".
  in.trackerStatus = std::string(analysis::toString(face.source)) + ": " +
                     (face.ok() ? "tracking"
                      : face.status == analysis::FitStatus::kLost ? "lost"
                                                                  : "not converged") +
                     "   mode: " + controller_.modeText() +
                     (pose ? std::string("   drive: ") + avatar::toString(pose->drive) : "") +
                     // --react: the rule the avatar is reacting by ("-": none fires).
                     (pose && pose->react
                          ? "   react: " + (pose->reaction.empty() ? std::string("-")
                                                                   : std::string(pose->reaction))
                          : std::string());
  in.faceInset = control ? &faceInset_ : nullptr;
  in.helpLines = &ViewController::helpLines();
  in.toggles = controller_.toggles();
  composer_.compose(in, view_);
  if (video_) {
    if (auto shown = video_->show(view_); !shown) return shown;
  }
  if (window_) {
    if (auto shown = window_->show(view_); !shown) return shown;
  }
  return {};
}

core::Result<void> Presenter::refresh(const avatar::AvatarPose& pose) {
  if (view_.empty() || !renderer_ || !controller_.toggles().avatar) return {};
  gl_->makeCurrent();
  renderer_->render(pose.weights, pose.head, avatarImage_);
  // Only the avatar's pixels change: the HUD strip, the separator line and the help box that the
  // last compose() drew over the panel stay.
  const cv::Rect panel = composer_.avatarRect();
  const render::ViewToggles& t = controller_.toggles();
  const int top = t.hud ? render::ViewComposer::kHudHeight : 0;
  if (!t.help && avatarImage_.size() == panel.size() && panel.height > top && panel.width > 1) {
    const cv::Rect from(1, top, panel.width - 1, panel.height - top);
    avatarImage_(from).copyTo(view_(from + panel.tl()));
  }
  if (window_) return window_->show(view_);
  return {};
}

bool Presenter::closeRequested() { return window_ && window_->closeRequested(); }

core::Result<void> Presenter::finish() {
  if (video_) return video_->finish();
  return {};
}

}  // namespace mimic::app
