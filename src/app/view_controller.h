// Keyboard and mouse control of the composed view (thesis 4.3.3 interactive control).
//
// Keys (characters, so they follow the keyboard layout): see shortcuts(); `?` shows them.
// Mouse: pressing inside the manifold disk grabs the point: while held, the point follows the
// cursor (clamped to the disk) and the mode switches to kControl, where the avatar and the
// face inset follow the dragged point instead of the tracked face; `i` goes back to kImitate.
// A plain state machine: no window, no GL, so it is tested by feeding events. What changes the
// avatar or the analysis (switch the drive, follow the dragged point or the face, tracker and
// noise on/off) is emitted as commands (takeCommands) that the main loop applies to the stages
// it owns (app/display_stage.h); the view's own toggles stay here.
// Thread safety: none; the main thread owns it.
#pragma once

#include <string>
#include <vector>

#include "render/frame_sink.h"
#include "render/panels/view_composer.h"

namespace mimic::app {

enum class ControlMode { kImitate, kControl };

// What the main loop is asked to do.
struct ViewCommand {
  enum class Kind {
    kSwitchDrive,  // mimic <-> retarget
    kFollow,       // follow `point` (disk coordinates) when `on`, the tracked face otherwise
    kTracker,      // tracker on / off
    kNoise,        // motion noise on / off
  } kind;
  bool on = false;
  cv::Point2f point{0, 0};
};

struct Shortcut {
  char key;
  const char* description;
};

class ViewController {
 public:
  // `diskRect`: where the manifold widget is drawn in the view; `controllable`: a person
  // model is loaded (dragging and kControl need its control map).
  ViewController(cv::Rect diskRect, bool controllable)
      : diskRect_(diskRect), controllable_(controllable) {}

  void handle(const render::InputEvent& event);
  // The commands emitted since the last call, oldest first (appended to `out`, which keeps its
  // capacity: no allocation per frame once warm).
  void takeCommands(std::vector<ViewCommand>& out);

  const render::ViewToggles& toggles() const { return toggles_; }
  ControlMode mode() const { return mode_; }
  bool trackerEnabled() const { return tracker_; }
  bool noiseEnabled() const { return noise_; }
  bool dragging() const { return dragging_; }
  cv::Point2f controlPoint() const { return point_; }  // disk coordinates
  // Incremented whenever the control point changes (to redraw the face inset only then).
  int controlRevision() const { return revision_; }

  static const std::vector<Shortcut>& shortcuts();
  // The help box text: one line per shortcut plus the mouse hint.
  static const std::vector<std::string>& helpLines();
  // A short status for the HUD, e.g. "imitate" or "control (drag the disk point)".
  std::string modeText() const;

 private:
  void moveTo(cv::Point2f px);
  void emit(ViewCommand::Kind kind, bool on) { commands_.push_back({kind, on, point_}); }
  void emitFollow() { emit(ViewCommand::Kind::kFollow, mode_ == ControlMode::kControl); }
  cv::Rect diskRect_;
  bool controllable_;
  render::ViewToggles toggles_;
  ControlMode mode_ = ControlMode::kImitate;
  bool tracker_ = true, noise_ = true, dragging_ = false;
  cv::Point2f point_{0, 0};
  int revision_ = 0;
  std::vector<ViewCommand> commands_;
};

}  // namespace mimic::app
