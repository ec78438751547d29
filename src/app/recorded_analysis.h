// The analysis a recorded session already holds: its trace.jsonl, the live run's per-frame
// FaceFit (format in app/trace_writer.h). `mimic replay <session> --analysis recorded` shows the
// frames and drives the avatar from what the live run saw, instead of tracking them again: the
// same landmarks, pose and appearance, so the motion models and the reading can be studied on
// exactly the recorded input (and a replay costs no tracking).
//
// Each line is read by analysis::readFitTrace (analysis/fitting/fit_trace.h): seq, ts_us,
// status, fit source, residual and iterations, detector_ran, and when status is ok the 68
// landmarks, the pose angles and (recorded with a person model) the appearance vector. Not in
// the trace, so left at their defaults: the head pose's scale and image translation and
// facesDetected; nothing after the analysis thread reads them. On top of the reader, a seq may
// appear once only and every appearance vector has the same length. The live run drops frames (latest-wins mailboxes), so some frames have no line: find()
// returns null for them. A torn last line (a recorder killed mid-write) is ignored and counted.
//
// Errors name the file and the line, e.g.
//   "<path>: line 7: not valid JSON"
//   "<path>: line 7: landmarks: expected 68 [x, y] points, got 3"
//   "<path>: line 7: status: \"fine\" is not ok, lost or not_converged"
//   "<path>: line 9: seq 4 appears twice (first on line 5)"
//   "<path>: line 9: appearance has 12 values, line 2's has 14"
// Thread safety: immutable after load(); find() may be called from any thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analysis/fitting/face_fit.h"
#include "core/error.h"

namespace mimic::app {

class RecordedAnalysis {
 public:
  static core::Result<RecordedAnalysis> load(const std::string& tracePath);

  // The recorded fit of frame `seq`, or null when the live run did not analyse it.
  const analysis::FaceFit* find(int64_t seq) const;
  size_t size() const { return fits_.size(); }
  // Length of the recorded appearance vectors (every ok line that has one agrees); 0 when the
  // session was recorded without a person model.
  int appearanceSize() const { return appearanceSize_; }
  int64_t okFrames() const { return okFrames_; }
  int64_t tornBytes() const { return tornBytes_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<analysis::FaceFit> fits_;  // sorted by seq
  int appearanceSize_ = 0;
  int64_t okFrames_ = 0;
  int64_t tornBytes_ = 0;
};

}  // namespace mimic::app
