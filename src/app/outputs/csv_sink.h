// Live Link Face CSV (--export-csv FILE): the ARKit curves as Epic's Live Link Face app exports
// them, so Unreal's LiveLinkFaceImporter and the Blender add-ons that read its takes import
// mimic's performance.
//
// Layout (Live Link Face's, column for column):
//   Timecode,BlendShapeCount,EyeBlinkLeft,...,TongueOut,HeadYaw,HeadPitch,HeadRoll,
//   LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll
// the 52 blendshapes in Live Link Face's order (kLiveLinkFaceColumns; not ARKit's alphabetical
// one), BlendShapeCount 61 (52 + head + eyes), one row per displayed frame. Timecode: the
// frame's timestamp as HH:MM:SS:FF.mmm at 60 frames per second (Live Link Face's rate): FF the
// frame within the second, .mmm the fraction of that frame, so the time reads back to 9 us.
// Head yaw, pitch and roll: the pose's head rotation in radians (Live Link Face's unit), mimic's
// signs (avatar_pose.h). Eye rotations: 0 (mimic does not track gaze yet).
// Written as it goes (core::AppendFile, one write(2) per row): a killed run leaves a file that
// is whole up to its last row. Not thread-safe: the main thread writes it.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "app/outputs/pose_sink.h"
#include "core/atomic_file.h"

namespace mimic::app {

// Live Link Face's 52 blendshape columns, in its order; each is the ARKit name capitalised.
extern const std::array<std::string_view, 52> kLiveLinkFaceColumns;
// The whole header line (no newline).
std::string liveLinkFaceHeader();
// "HH:MM:SS:FF.mmm" at 60 fps for a time in microseconds (>= 0), and back (nullopt if malformed).
std::string liveLinkFaceTimecode(int64_t us);
std::optional<int64_t> parseLiveLinkFaceTimecode(std::string_view timecode);

class CsvSink final : public PoseSink {
 public:
  // Creates (truncates) the file and writes the header. Fails naming the file.
  static core::Result<std::unique_ptr<CsvSink>> open(const std::string& path);
  const char* name() const override { return name_.c_str(); }
  core::Result<void> write(const SinkFrame& frame) override;
  core::Result<void> finish() override;

 private:
  CsvSink(core::AppendFile file, std::string name) : file_(std::move(file)), name_(std::move(name)) {}
  core::AppendFile file_;
  std::string name_;
  std::array<int, 52> arkitIndex_{};  // kArkitNames index of each column
  std::string row_;                   // reused: no allocation per row after the first
};

}  // namespace mimic::app
