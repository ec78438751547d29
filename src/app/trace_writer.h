// Writes the per-frame trace: one JSON object per processed frame (JSON Lines).
//
//   {"seq":..,"ts_us":..,"status":"ok|lost","landmarks":[[x,y] x68],"timings_us":{...}}
//
// Later features add fields; existing ones keep their meaning (backwards compatible).
// The file is written to "<path>.partial" and renamed into place by finish(), so a trace is
// never left half-written under its real name. Not thread-safe: one writer thread.
#pragma once

#include <cstdio>
#include <string>

#include "analysis/face_observation.h"
#include "core/error.h"
#include "core/stage_timings.h"

namespace mimic::app {

class TraceWriter {
 public:
  static core::Result<TraceWriter> open(const std::string& path);
  TraceWriter(TraceWriter&& other) noexcept;
  TraceWriter& operator=(TraceWriter&&) = delete;
  ~TraceWriter();  // an unfinished trace is removed

  void write(const analysis::FaceObservation& face, const core::StageTimings& timings);

  // Flushes and renames the trace into place.
  core::Result<void> finish();

 private:
  TraceWriter(std::string path, std::FILE* file) : path_(std::move(path)), file_(file) {}
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string line_;  // reused per frame
};

}  // namespace mimic::app
