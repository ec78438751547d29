// Reads the avatar's motion out of a pipeline trace (app/trace_writer.h): per line, "ts_us" and
// "avatar":{"drive","weights":{"<morph name>":w,...},"head":{"yaw","pitch","roll"}}, as the
// keyed series `mimic export-gltf` turns into a glTF animation (avatar/model/gltf_animation.h).
//
// `path` is a trace file or a session folder from `mimic record` (its capture::kSessionTrace).
// The morph channels are those of the first line; every later line must give each of them.
// A torn last line (a recorder killed mid-write, core::readCompleteLines) is not read, and
// counted. Keys must be strictly increasing in time: a line whose ts_us is not after the last
// kept one is dropped, and counted (the first is kept).
// Errors name the file and line: "<path>: line 3: no avatar weights: replay with an avatar",
// "<path>: line 7: not JSON", "<path>: line 2: avatar weight 'jawOpen' missing", "<path>: no
// frames". The fit fields are not read here (analysis/fitting/fit_trace.h reads those).
// Stateless, thread-safe.
#pragma once

#include <cstdint>
#include <string>

#include "avatar/model/gltf_export.h"
#include "core/error.h"

namespace mimic::app {

struct AvatarTrace {
  std::string path;  // the trace file read
  avatar::AnimationTrack track;
  std::string drive;       // the first line's avatar.drive
  int lines = 0;           // complete lines read
  int droppedRepeats = 0;  // lines dropped: ts_us not after the previous kept line's
  int64_t tornBytes = 0;   // bytes of a torn last line, not read
};

core::Result<AvatarTrace> readAvatarTrace(const std::string& traceOrSession);

}  // namespace mimic::app
