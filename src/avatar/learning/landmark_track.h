// A landmark track: per-frame 68-point iBUG landmarks over time, as read from a pipeline trace.
//
// Traces are JSON Lines written by `mimic replay --trace` (app/trace_writer.h), one object per
// processed frame: {"seq":N,"ts_us":T,"status":"ok"|"lost","landmarks":[[x,y] x68],...}.
// Each line is decoded by analysis::parseFitTraceLine (analysis/fitting/fit_trace.h), without
// requiring "seq" or "pose"; unknown fields are ignored (the trace format only grows). Landmarks
// are taken as written (double). Blank lines are skipped; an unfinished last line is an error.
// Lost frames are kept, marked, so gaps stay visible to the motion analysis (thesis 5.1.3 learns
// from tracked recordings).
#pragma once

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

#include "analysis/landmarks/face_observation.h"
#include "avatar/motion/motion_signals.h"  // Shape68
#include "core/error.h"

namespace mimic::avatar {

// What it represents: one recording's landmarks in image pixels, frame by frame.
// Guarantees (from the readers): timestamps strictly increasing; landmarksPx[i] is all zero
// when ok[i] == 0. Plain data, safe to share read-only between threads.
struct LandmarkTrack {
  std::string name;                   // file stem, used in reports
  std::vector<int64_t> timestampsUs;  // capture timestamps
  std::vector<uint8_t> ok;            // 1 = tracked, 0 = lost
  std::vector<Shape68> landmarksPx;   // image pixels, valid where ok

  size_t size() const { return timestampsUs.size(); }
  size_t okCount() const;
};

// Reads a trace file. Errors name the file and line: "<file>:<line>: <what is wrong>".
core::Result<LandmarkTrack> readLandmarkTrack(const std::string& path);

// Same, from a stream; `source` names it in errors and becomes the track name's basis.
core::Result<LandmarkTrack> parseLandmarkTrack(std::istream& in, const std::string& source);

}  // namespace mimic::avatar
