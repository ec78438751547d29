// The main-thread end of the pipeline: everything the user sees, for one run.
//
// Per analysed frame: input events -> ViewController; the avatar (avatar::AvatarDriver in its
// drive, mimic / retarget / landmarks, `d` switches; AvatarRenderer offscreen) following the
// tracked face, or the disk point the user drags; the manifold widget with the live point,
// trail, label and intensity (when a person model is loaded); the face synthesised at the
// dragged point; composition (ViewComposer) and the sinks (video file, window).
// Clock: headless, the motion models step on the frames' timestamps (replays are deterministic);
// in a window they step on the monotonic clock, and refresh() advances and redraws the avatar
// between analysis results (display rate), so it never freezes while the analysis runs.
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
#include "avatar/drive/avatar_driver.h"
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
  std::string avatarLandmarksPath;  // sidecar landmark file; empty = beside the avatar, if any
  std::string dynamicsPath; // motion-model parameters; empty = the shipped defaults
  uint64_t seed = 1;        // motion noise (deterministic replays)
  std::string source;       // for the HUD
  std::string drive;        // "mimic", "retarget" or "" (mimic with a person model, else landmarks)
  bool draw = true;         // false: drive the avatar only (a trace-only run): no GL, no view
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
  // Between analysis results: steps the motion models to `nowUs` (same clock as present's),
  // re-renders the avatar panel and shows the view again. No-op before the first frame or
  // without an avatar.
  core::Result<void> refresh(int64_t nowUs);
  bool closeRequested();
  bool trackerEnabled() const { return controller_.trackerEnabled(); }
  core::Result<void> finish();

  // For tests: feed events as a window would, and look at the last composed image.
  void inject(const render::InputEvent& event) { controller_.handle(event); }
  const cv::Mat& lastView() const { return view_; }
  const ViewController& controller() const { return controller_; }
  const render::ViewComposer& composer() const { return composer_; }
  std::span<const float> avatarWeights() const;
  // The driver (null without the imitate layout), for the trace and tests.
  const avatar::AvatarDriver* driver() const { return driver_ ? &*driver_ : nullptr; }
  const std::vector<std::string>& channelNames() const { return channelNames_; }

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
  std::optional<avatar::AvatarDriver> driver_;
  std::vector<std::string> channelNames_;
  int driveSwitches_ = 0;  // ViewController's count already applied
  std::unique_ptr<render::FrameSink> video_, window_;
  render::ManifoldWidgetState disk_;  // its trail is the reading history (oldest first)
  cv::Mat avatarImage_, faceInset_, faceGrey_, view_;
  int faceRevision_ = -1;
  int64_t lastStepUs_ = -1;
  std::vector<render::InputEvent> events_;
};

}  // namespace mimic::app
