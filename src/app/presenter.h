// The main-thread end of the pipeline that draws: everything the user sees, for one run.
//
// Per analysed frame: the avatar pose it is handed (AvatarPose, the avatar stage's output, a
// value: app/display_stage.h owns the driver) rendered offscreen (AvatarRenderer); the manifold
// widget with the live point, trail, label and intensity (when a person model is loaded); the
// face synthesised at the dragged point; composition (ViewComposer) and the sinks (video file,
// window). Input: the window's events go to the ViewController (pollInput), whose commands the
// caller takes and applies; the view's own toggles (panels, help) act here.
// Between analysis results, refresh() redraws the avatar panel with a newer pose (display rate),
// so it never freezes while the analysis runs.
// Without an OpenGL context (no display), the avatar panel is disabled with a warning and the
// rest still runs; the read layout needs no GL at all.
// Thread safety: main thread only (GLFW). No allocation per frame after the first frames,
// except inside OpenCV drawing and the encoder.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "analysis/fitting/face_fit.h"
#include "analysis/person_model/expression_reader.h"
#include "app/view_controller.h"
#include "avatar/avatar_pose.h"
#include "avatar/model/avatar_model.h"
#include "capture/frame.h"
#include "core/error.h"
#include "render/frame_sink.h"
#include "render/gl/avatar_renderer.h"
#include "render/gl/gl_context.h"
#include "render/panels/view_composer.h"

namespace mimic::app {

struct PresenterOptions {
  render::ViewLayout layout = render::ViewLayout::kImitate;
  cv::Size viewSize{1280, 720};
  bool window = false;
  std::string title = "mimic";
  std::string outPath;      // composed video, optional
  std::string codec = "auto";  // render::openVideoFileSink: "auto" or a FourCC
  double fps = 25;          // of the output video
  std::string source;       // for the HUD
};

class Presenter {
 public:
  // Opens the outputs and, given the avatar model (the imitate layout), its renderer. Fails when
  // an output cannot be opened; a missing GL context only disables the avatar panel.
  static core::Result<std::unique_ptr<Presenter>> create(
      const PresenterOptions& options, const analysis::ExpressionReader* reader,
      const avatar::AvatarModel* avatar);
  ~Presenter();

  // The window's input events since the last call, to the controller.
  void pollInput();
  // The controller's commands since the last call (see ViewController::takeCommands).
  void takeCommands(std::vector<ViewCommand>& out) { controller_.takeCommands(out); }

  // One analysed frame with the avatar's pose after it (null: no avatar).
  core::Result<void> present(const capture::Frame& frame, const analysis::FaceFit& face,
                             const analysis::ExpressionReading& reading,
                             const avatar::AvatarPose* pose, double fps, double latencyMs);
  // Between analysis results: re-renders the avatar panel at `pose` and shows the view again.
  // No-op before the first present() or without an avatar panel.
  core::Result<void> refresh(const avatar::AvatarPose& pose);
  // A view has been composed (refresh() has something to redraw).
  bool hasView() const { return !view_.empty(); }
  bool closeRequested();
  core::Result<void> finish();

  // For tests: feed events as a window would, and look at the last composed image.
  void inject(const render::InputEvent& event) { controller_.handle(event); }
  const cv::Mat& lastView() const { return view_; }
  const ViewController& controller() const { return controller_; }
  const render::ViewComposer& composer() const { return composer_; }

 private:
  Presenter(const PresenterOptions& options, const analysis::ExpressionReader* reader);
  void updateManifold(const analysis::ExpressionReading& reading);

  PresenterOptions options_;
  const analysis::ExpressionReader* reader_;
  render::ViewComposer composer_;
  ViewController controller_;
  std::unique_ptr<render::GlContext> gl_;
  std::unique_ptr<render::AvatarRenderer> renderer_;
  std::unique_ptr<render::FrameSink> video_, window_;
  render::ManifoldWidgetState disk_;  // its trail is the reading history (oldest first)
  cv::Mat avatarImage_, faceInset_, faceGrey_, view_;
  int faceRevision_ = -1;
  std::vector<render::InputEvent> events_;
};

}  // namespace mimic::app
