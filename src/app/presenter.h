// The main-thread end of the pipeline: everything the user sees, for one run.
//
// Per analysed frame: input events -> ViewController; the avatar (AvatarDriver: motion models
// at the frames' own clock, so replays are deterministic; AvatarRenderer offscreen) following
// the tracked face, or the disk point the user drags; the manifold widget with the live point,
// trail, label and intensity (when a person model is loaded); the face synthesised at the
// dragged point; composition (ViewComposer) and the sinks (video file, window).
// Without an OpenGL context (no display), the avatar panel is disabled with a warning and the
// rest still runs; the read layout needs no GL at all.
// Thread safety: main thread only (GLFW). No allocation per frame after the first frames,
// except inside OpenCV drawing and the encoder.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "analysis/fitting/face_fit.h"
#include "analysis/person_model/expression_reader.h"
#include "app/avatar_driver.h"
#include "app/view_controller.h"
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
  std::string codec = "mp4v";
  double fps = 25;          // of the output video
  std::string avatarPath;   // glTF/GLB; empty = the generated default head
  std::string dynamicsPath; // motion-model parameters; empty = the shipped defaults
  uint64_t seed = 1;        // motion noise (deterministic replays)
  std::string source;       // for the HUD
};

class Presenter {
 public:
  // Opens the outputs and the avatar. Fails when an output cannot be opened or a given avatar
  // or dynamics file is unusable; a missing GL context only disables the avatar.
  static core::Result<std::unique_ptr<Presenter>> create(
      const PresenterOptions& options, const analysis::ExpressionReader* reader);
  ~Presenter();

  core::Result<void> present(const capture::Frame& frame, const analysis::FaceFit& face,
                             const analysis::ExpressionReading& reading, double fps,
                             double latencyMs);
  bool closeRequested();
  bool trackerEnabled() const { return controller_.trackerEnabled(); }
  core::Result<void> finish();

  // For tests: feed events as a window would, and look at the last composed image.
  void inject(const render::InputEvent& event) { controller_.handle(event); }
  const cv::Mat& lastView() const { return view_; }
  const ViewController& controller() const { return controller_; }
  const render::ViewComposer& composer() const { return composer_; }
  std::span<const float> avatarWeights() const;

 private:
  Presenter(const PresenterOptions& options, const analysis::ExpressionReader* reader);
  void updateManifold(const analysis::ExpressionReading& reading);

  PresenterOptions options_;
  const analysis::ExpressionReader* reader_;
  render::ViewComposer composer_;
  ViewController controller_;
  std::unique_ptr<render::GlContext> gl_;
  std::optional<avatar::AvatarModel> avatarModel_;
  std::unique_ptr<render::AvatarRenderer> renderer_;
  std::optional<AvatarDriver> driver_;
  std::unique_ptr<render::FrameSink> video_, window_;
  render::ManifoldWidgetState disk_;  // its trail is the reading history (oldest first)
  cv::Mat avatarImage_, faceInset_, faceGrey_, view_;
  int faceRevision_ = -1;
  int64_t lastTimestampUs_ = -1;
  std::vector<render::InputEvent> events_;
};

}  // namespace mimic::app
