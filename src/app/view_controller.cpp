#include "app/view_controller.h"

#include <cmath>

#include "render/panels/manifold_widget.h"

namespace mimic::app {

const std::vector<Shortcut>& ViewController::shortcuts() {
  static const std::vector<Shortcut> kShortcuts = {
      {'?', "show / hide this help"},
      {'c', "camera panel"},
      {'l', "landmark mesh on the camera"},
      {'a', "avatar panel"},
      {'m', "manifold disk"},
      {'u', "HUD line"},
      {'t', "tracker on / off (avatar relaxes)"},
      {'i', "back to imitating the tracked face"},
      {'n', "motion noise on / off"},
      {'d', "drive: mimic (manifold + motion models) / retarget (map A)"},
      {'r', "put the disk point back at the neutral"},
  };
  return kShortcuts;
}

const std::vector<std::string>& ViewController::helpLines() {
  static const std::vector<std::string> kLines = [] {
    std::vector<std::string> lines;
    for (const Shortcut& s : shortcuts()) lines.push_back(std::string(1, s.key) + "   " + s.description);
    lines.push_back("drag the disk point: control the face (needs --person)");
    lines.push_back("Esc or close the window: quit");
    return lines;
  }();
  return kLines;
}

std::string ViewController::modeText() const {
  std::string s = mode_ == ControlMode::kImitate ? "imitate" : "control";
  if (!tracker_) s += ", tracker off";
  if (!noise_) s += ", noise off";
  return s;
}

void ViewController::moveTo(cv::Point2f px) {
  const render::DiskGeometry g = render::diskGeometry(diskRect_.size());
  cv::Point2f p = g.toDisk(px - cv::Point2f(diskRect_.tl()));
  const float norm = std::hypot(p.x, p.y);
  if (norm > 1) p *= 1.0f / norm;
  if (p != point_) {
    point_ = p;
    ++revision_;
  }
}

void ViewController::takeCommands(std::vector<ViewCommand>& out) {
  out.insert(out.end(), commands_.begin(), commands_.end());
  commands_.clear();
}

void ViewController::handle(const render::InputEvent& e) {
  using Kind = render::InputEvent::Kind;
  switch (e.kind) {
    case Kind::kChar:
      switch (e.character) {
        case '?': case 'h': toggles_.help = !toggles_.help; break;
        case 'c': toggles_.camera = !toggles_.camera; break;
        case 'l': toggles_.landmarks = !toggles_.landmarks; break;
        case 'a': toggles_.avatar = !toggles_.avatar; break;
        case 'm': toggles_.manifold = !toggles_.manifold; break;
        case 'u': toggles_.hud = !toggles_.hud; break;
        case 't': tracker_ = !tracker_; emit(ViewCommand::Kind::kTracker, tracker_); break;
        case 'i':
          mode_ = ControlMode::kImitate;
          dragging_ = false;
          emitFollow();
          break;
        case 'n': noise_ = !noise_; emit(ViewCommand::Kind::kNoise, noise_); break;
        case 'd': emit(ViewCommand::Kind::kSwitchDrive, true); break;
        case 'r':
          if (point_ != cv::Point2f(0, 0)) {
            point_ = {0, 0};
            ++revision_;
            if (mode_ == ControlMode::kControl) emitFollow();
          }
          break;
        default: break;
      }
      break;
    case Kind::kMousePress: {
      if (!controllable_ || !toggles_.manifold) break;
      const render::DiskGeometry g = render::diskGeometry(diskRect_.size());
      const cv::Point2f d = g.toDisk(e.pos - cv::Point2f(diskRect_.tl()));
      if (diskRect_.contains(cv::Point(cvFloor(e.pos.x), cvFloor(e.pos.y))) &&
          std::hypot(d.x, d.y) <= 1.15f) {
        dragging_ = true;
        mode_ = ControlMode::kControl;
        moveTo(e.pos);
        emitFollow();
      }
      break;
    }
    case Kind::kMouseMove:
      if (dragging_) {
        const int before = revision_;
        moveTo(e.pos);
        if (revision_ != before) emitFollow();
      }
      break;
    case Kind::kMouseRelease:
      dragging_ = false;
      break;
  }
}

}  // namespace mimic::app
