// Writes the per-frame trace: one JSON object per processed frame (JSON Lines).
//
//   {"seq":..,"ts_us":..,"status":"ok|lost|not_converged","landmarks":[[x,y] x68],
//    "detector_ran":..,"pose":{"yaw":..,"pitch":..,"roll":..},"appearance":[c...],
//    "fit":{"residual":..,"iterations":..,"source":"aam|dlib"},"timings_us":{...}}
// landmarks are empty unless status is ok; pose (degrees, renderer convention of
// analysis/fitting/head_pose.h) only when ok; appearance (the pose-free appearance vector) only
// with a person model; fit.residual is -1 when the fitter found no texture to fit.
// With a person model (read, or replay --person), also
//   "manifold":{"point":[x,y],"radius":..,"nearest":i,"label":"..","error":..}
// (disk coordinates; nearest -1 and label "" at the neutral), or "manifold":null when the face
// was not read (lost).
//
// With an avatar (replay/live with the avatar panel, or a trace-only run), also
//   "avatar":{"drive":"mimic|retarget|landmarks","weights":{"<morph name>":w,...},
//             "head":{"yaw":..,"pitch":..,"roll":..}}
// (every morph channel's weight in [0, 1] after the frame's display step; head in degrees);
// with --react, after "head": "reaction":"<rule name>" ("" when no rule is reacting).
//
// Every line also has the frame's timestamps on the monotonic clock and its latency (see
// app/pipeline.h): "times_us":{"capture":..,"arrival":..,"analysed":..,"displayed":..},
// "latency_us":.. (capture is the source's timestamp: a camera's driver stamp, a file's media
// time, which is not on the monotonic clock).
//
// Later features add fields; existing ones keep their meaning (backwards compatible).
// open(): the file is written to "<path>.partial" and renamed into place by finish()
// (core/atomic_file.h), so a trace is never left half-written under its real name.
// openAppend() (session traces, which must survive the process being killed): every line goes
// to <path> itself as it is written; a killed writer leaves every line but perhaps a torn
// last one (readers use core::readCompleteLines). Not thread-safe: one writer thread.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/fitting/face_fit.h"
#include "avatar/avatar_pose.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/stage_timings.h"

namespace mimic::app {

class TraceWriter {
 public:
  static core::Result<TraceWriter> open(const std::string& path);
  static core::Result<TraceWriter> openAppend(const std::string& path);  // starts empty
  TraceWriter(TraceWriter&& other) noexcept = default;
  TraceWriter& operator=(TraceWriter&&) = delete;
  ~TraceWriter() = default;  // an unfinished open() trace is removed; an append trace stays

  struct Manifold {
    bool valid = false;
    float x = 0, y = 0, radius = 0, error = 0;
    int nearest = -1;
    std::string_view label;
  };
  // The avatar's morph channel names, one per AvatarPose weight (before the first pose).
  void setAvatarChannels(std::vector<std::string> names) { names_ = std::move(names); }
  struct Times {
    int64_t captureUs = 0, arrivalUs = 0, analysedUs = 0, displayedUs = 0, latencyUs = 0;
  };
  void write(const analysis::FaceFit& face, const core::StageTimings& timings,
             const Manifold* manifold = nullptr, const avatar::AvatarPose* avatar = nullptr,
             const Times* times = nullptr);

  // Flushes and renames the trace into place (open()), or syncs and closes it (openAppend());
  // reports the first failed write.
  core::Result<void> finish();

 private:
  TraceWriter(std::string path) : path_(std::move(path)) {}
  std::string path_;
  std::optional<core::AtomicFile> atomic_;
  std::optional<core::AppendFile> append_;
  std::optional<core::Error> error_;  // the first failed write
  bool finished_ = false;
  std::vector<std::string> names_;  // avatar channels
  std::string line_;  // reused per frame
};

}  // namespace mimic::app
