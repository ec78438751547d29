// Outputs beyond the window: sinks of the avatar stage's AvatarPose stream (DESIGN.md "the main
// loop": AvatarDriver::step -> AvatarPose -> {presenter, trace writer, output sinks}).
//
// The main thread (app/main_thread.h) hands every sink one SinkFrame per displayed frame, after
// the presenter and before the trace, as a value; a sink keeps nothing of it but what it sends.
// Sinks: VMC over OSC (vmc_sink.h), Live Link Face CSV (csv_sink.h). Which ones run is decided
// once by makeSinks (sinks.h) from the command line's OutputOptions.
// Thread safety: main thread only; write() must not block on a receiver (a sink that cannot
// deliver drops and says so once) and must not allocate per frame after the first.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "analysis/person_model/expression_reader.h"
#include "avatar/avatar_pose.h"
#include "core/error.h"

namespace mimic::app {


struct SinkFrame {
  int64_t seq = 0;               // the frame's sequence number
  int64_t timestampUs = 0;       // the frame's capture timestamp (a file's media time)
  const avatar::AvatarPose* pose = nullptr;  // never null in write()
  // The pose's 52 weights by ARKit name, in avatar::kArkitNames order (arkit_frame.h; 0 where
  // the avatar has no such morph).
  std::span<const float> arkit;
  // The reading (with a person model; valid false when the face was not read) and the label of
  // its nearest direction ("" at the neutral or without a person model).
  const analysis::ExpressionReading* reading = nullptr;
  std::string_view label;
};

class PoseSink {
 public:
  virtual ~PoseSink() = default;
  virtual const char* name() const = 0;  // for messages: "VMC 127.0.0.1:39539", "CSV out.csv"
  // One displayed frame. An error stops the run (the outputs written so far are completed);
  // a sink whose receiver is merely absent does not fail.
  virtual core::Result<void> write(const SinkFrame& frame) = 0;
  // End of the run: flush and close (files renamed into place or synced). Called once.
  virtual core::Result<void> finish() { return {}; }
};

}  // namespace mimic::app
