#include "avatar/learning/landmark_track.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analysis/fitting/fit_trace.h"

namespace mimic::avatar {

size_t LandmarkTrack::okCount() const {
  return static_cast<size_t>(std::count(ok.begin(), ok.end(), uint8_t{1}));
}

namespace {

std::string where(const std::string& source, size_t line) {
  return source + ":" + std::to_string(line) + ": ";
}

// This reader's wording of a line's fault (older than the trace reader's, which it falls back
// to for the fields it did not read before).
std::string describe(const analysis::FitTraceError& e) {
  using Fault = analysis::FitTraceError::Fault;
  switch (e.fault) {
    case Fault::kNotJson:
    case Fault::kNotObject: return "not a JSON object";
    case Fault::kTimestampMissing: return "missing \"ts_us\"";
    case Fault::kTimestampNotInteger: return "\"ts_us\" is not an integer";
    case Fault::kStatusMissing: return "missing \"status\"";
    case Fault::kStatusNotString:
    case Fault::kStatusUnknown:
      return "\"status\" must be \"ok\", \"lost\" or \"not_converged\", got " +
             (e.fault == Fault::kStatusUnknown ? nlohmann::json(e.value).dump() : e.value);
    case Fault::kLandmarksMissing: return "missing \"landmarks\"";
    case Fault::kLandmarksNotArray:
    case Fault::kLandmarksCount:
      return "\"landmarks\" must hold " + std::to_string(kMarkers) + " points, got " +
             (e.fault == Fault::kLandmarksCount ? std::to_string(e.count) : std::string("none"));
    case Fault::kLandmarkNotPoint: return "landmark " + std::to_string(e.index) + " is not [x,y]";
    case Fault::kLandmarkNotFinite:
      return "landmark " + std::to_string(e.index) + " is not finite";
    default: return e.message();
  }
}

}  // namespace

core::Result<LandmarkTrack> parseLandmarkTrack(std::istream& in, const std::string& source) {
  LandmarkTrack track;
  track.name = std::filesystem::path(source).stem().string();
  const analysis::FitTraceOptions options{.requireSeq = false, .requirePose = false};
  std::string text;
  size_t lineNo = 0;
  while (std::getline(in, text)) {
    ++lineNo;
    if (std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); }))
      continue;  // tolerate blank lines (e.g. a trailing newline pair)
    auto rec = analysis::parseFitTraceLine(text, options);
    if (!rec) return core::fail(where(source, lineNo) + describe(rec.error()));
    const int64_t tsUs = rec->fit.timestampUs;
    if (!track.timestampsUs.empty() && tsUs <= track.timestampsUs.back())
      return core::fail(where(source, lineNo) + "\"ts_us\" " + std::to_string(tsUs) +
                        " is not after the previous frame's " +
                        std::to_string(track.timestampsUs.back()));
    track.timestampsUs.push_back(tsUs);
    track.ok.push_back(rec->fit.ok() ? 1 : 0);
    track.landmarksPx.push_back(rec->landmarks);
  }
  if (in.bad()) return core::fail(source + ": read error");
  if (track.timestampsUs.empty()) return core::fail(source + ": no frames");
  return track;
}

core::Result<LandmarkTrack> readLandmarkTrack(const std::string& path) {
  std::ifstream in(path);
  if (!in) return core::fail(path + ": cannot open trace");
  return parseLandmarkTrack(in, path);
}

}  // namespace mimic::avatar
