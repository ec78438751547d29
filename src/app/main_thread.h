// The main thread's stages for one run (app/pipeline.h draws the whole pipeline):
//
//   AnalysedFrame (FaceFit + reading) --> AvatarDriver::stepTo --> AvatarPose --+--> Presenter (draw)
//                  \                                                           +--> output sinks (VMC, CSV)
//                   \                                                          \--> TraceWriter (data)
//                    \-------------------------------------------------------------^
// The main thread owns the avatar rig (avatar/drive/avatar_rig.h: the model and its driver) and
// hands the pose it steps to, as a value, to the presenter, the output sinks (app/outputs/) and
// the trace writer; nobody
// reaches into another stage for its state. The window's controls reach the stages as commands
// (ViewController::takeCommands) applied here: switch the drive, follow the dragged point or the
// face, noise on/off, and the tracker on/off (an atomic the analysis thread reads).
// Clock: headless, the motion models step on the frames' timestamps (replays are deterministic);
// in a window on the monotonic clock, which idle() also uses between frames, at display rate.
// Thread safety: main thread only (GLFW).
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "analysis/fitting/face_fit.h"
#include "analysis/person_model/expression_reader.h"
#include "app/outputs/arkit_frame.h"
#include "app/outputs/output_options.h"
#include "app/outputs/pose_sink.h"
#include "app/presenter.h"
#include "app/trace_writer.h"
#include "avatar/drive/avatar_rig.h"
#include "avatar/drive/avatar_spec.h"
#include "capture/frame.h"
#include "core/error.h"
#include "core/stage_timings.h"

namespace mimic::app {

// One frame as the analysis thread hands it to the main thread.
struct AnalysedFrame {
  capture::FramePtr frame;
  analysis::FaceFit face;
  analysis::ExpressionReading reading;
  core::StageTimings timings;
  int64_t analysedUs = 0;  // monotonic: the analysis thread finished this frame
  int64_t analysisUs = 0;  // time spent tracking and reading it
};

struct MainThreadOptions {
  PresenterOptions view;      // layout, size, window, outputs
  bool draw = false;          // a presenter (window or video); false: a trace-only run
  bool avatar = false;        // drive an avatar (the imitate layout, with a view or a trace;
                              // any layout with an output sink, which sends its pose)
  avatar::AvatarSpec spec;    // which avatar, landmarks, dynamics, seed, drive
  bool live = false;          // latency from the capture stamp (else from the arrival)
  OutputOptions outputs;      // --vmc, --export-csv: sinks of the pose stream (app/outputs/)
};

class MainThread {
 public:
  // trace: may be null. trackerEnabled: the flag the analysis thread reads ('t').
  MainThread(const MainThreadOptions& options, const analysis::ExpressionReader* reader,
             TraceWriter* trace, std::atomic<bool>& trackerEnabled)
      : options_(options), reader_(reader), trace_(trace), trackerEnabled_(trackerEnabled) {}

  // Builds the avatar rig (its notes logged), the output sinks and the presenter. Fails as
  // they do.
  core::Result<void> open();
  // One analysed frame: commands, avatar, presenter, trace. Returns the displayed time
  // (monotonic) and its latency through `displayedUs`/`latencyUs`.
  core::Result<void> frame(AnalysedFrame& item, double fps, int64_t& displayedUs,
                           int64_t& latencyUs);
  // No analysis result: in a window, steps the avatar to now and redraws its panel (display rate).
  core::Result<void> idle(int64_t nowUs);
  bool closeRequested() { return presenter_ && presenter_->closeRequested(); }
  // Completes the sinks and the presenter's outputs; the first error is returned.
  core::Result<void> finish();

  // For tests: the presenter (to inject events and look at the view; null without one) and the
  // pose last handed to it and the trace (null before the first frame or without an avatar).
  Presenter* presenter() { return presenter_.get(); }
  const avatar::AvatarPose* lastPose() const { return lastPose_; }

 private:
  void applyCommands();

  MainThreadOptions options_;
  const analysis::ExpressionReader* reader_;
  TraceWriter* trace_;
  std::atomic<bool>& trackerEnabled_;
  std::optional<avatar::AvatarRig> rig_;
  std::unique_ptr<Presenter> presenter_;
  std::vector<std::unique_ptr<PoseSink>> sinks_;
  std::optional<ArkitFrame> arkit_;  // the pose's ARKit weights, for the sinks
  std::vector<ViewCommand> commands_;
  const avatar::AvatarPose* lastPose_ = nullptr;
  std::optional<cv::Point2f> follow_;  // the dragged point the avatar follows, else the face
  double lastLatencyMs_ = -1;  // the HUD shows the previous frame's (this one is not shown yet)
};

}  // namespace mimic::app
