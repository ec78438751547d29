// The reader of pipeline traces: the JSON Lines that app/trace_writer.h writes, one per-frame
// FaceFit per line. Every reader of a trace decodes its lines here: the recorded analysis that
// `mimic replay --analysis recorded` drives the avatar from (app/recorded_analysis.h) and the
// landmark tracks the motion dynamics are learned from (avatar/learning/landmark_track.h).
//
// Decoded from each line: seq, ts_us, status, detector_ran, fit (residual, iterations, source),
// and when status is ok the 68 landmarks, the pose angles and the appearance vector. Unknown
// fields are ignored (the trace format only grows). Not in the trace, so left at their defaults:
// the head pose's scale and image translation, and facesDetected. Landmarks are kept twice: as
// written, in double (what the motion learning reads), and rounded to float in the FaceFit.
//
// Errors: parseFitTraceLine returns what is wrong with a line as a FitTraceError, whose
// message() reads e.g. "landmarks: expected 68 [x, y] points, got 3"; readFitTrace puts the file
// and line before it: "<path>: line 7: landmarks: expected 68 [x, y] points, got 3". A torn last
// line (a recorder killed mid-write, core::readCompleteLines) is not read, and counted.
// Stateless functions, thread-safe.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <expected>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/fitting/face_fit.h"
#include "core/error.h"

namespace mimic::analysis {

struct FitTraceOptions {
  bool requireSeq = true;   // a line without "seq" is an error (else seq is left 0)
  bool requirePose = true;  // an ok line without "pose" is an error (else the pose is left 0)
};

// One decoded line.
struct FitTraceRecord {
  FaceFit fit;        // everything the line holds (landmarksPx rounded to float)
  bool hasSeq = false;
  Shape68 landmarks;  // as written; zero unless ok
};

// What is wrong with a line. `index` is the landmark or appearance value concerned, `count` the
// number of landmarks found, `value` the offending JSON text or key.
struct FitTraceError {
  enum class Fault {
    kNotJson,
    kNotObject,
    kSeqMissing,  // missing or not an integer
    kSeqNegative,
    kTimestampMissing,
    kTimestampNotInteger,
    kStatusMissing,
    kStatusNotString,
    kStatusUnknown,
    kDetectorRan,
    kFitNotObject,
    kFitResidual,
    kFitIterations,
    kFitSource,
    kLandmarksMissing,
    kLandmarksNotArray,
    kLandmarksCount,
    kLandmarkNotPoint,
    kLandmarkNotFinite,
    kPose,  // value: the angle's key, or "" when "pose" itself is missing or not an object
    kAppearanceNotArray,
    kAppearanceValue,
  };
  Fault fault = Fault::kNotJson;
  int64_t index = 0;
  int64_t count = 0;
  std::string value;

  std::string message() const;
};

std::expected<FitTraceRecord, FitTraceError> parseFitTraceLine(std::string_view line,
                                                               const FitTraceOptions& options);

// The complete lines of a trace file, decoded, in file order.
struct FitTrace {
  std::vector<FitTraceRecord> records;  // records[i] is line i + 1
  int64_t tornBytes = 0;                // of an unfinished last line, not read
};

// check (optional) vets each record as it is read, in file order, given its 1-based line: a
// non-empty return is that line's error (the reader adds "<path>: line N: " before it). It is
// where a reader's own rules go (e.g. a seq appears once only).
using FitTraceCheck = std::function<std::string(const FitTraceRecord& record, size_t line)>;
core::Result<FitTrace> readFitTrace(const std::string& path, const FitTraceOptions& options = {},
                                    const FitTraceCheck& check = {});

}  // namespace mimic::analysis
