#include "analysis/fitting/fit_trace.h"

#include <nlohmann/json.hpp>
#include <utility>

#include "core/atomic_file.h"

namespace mimic::analysis {

namespace {

using nlohmann::json;
using Fault = FitTraceError::Fault;

std::unexpected<FitTraceError> fault(Fault f, int64_t index = 0, int64_t count = 0,
                                     std::string value = {}) {
  return std::unexpected<FitTraceError>(FitTraceError{f, index, count, std::move(value)});
}

}  // namespace

std::string FitTraceError::message() const {
  const std::string i = std::to_string(index);
  switch (fault) {
    case Fault::kNotJson: return "not valid JSON";
    case Fault::kNotObject: return "not a JSON object";
    case Fault::kSeqMissing: return "seq: missing or not an integer";
    case Fault::kSeqNegative: return "seq: " + i + " is negative";
    case Fault::kTimestampMissing:
    case Fault::kTimestampNotInteger: return "ts_us: missing or not an integer";
    case Fault::kStatusMissing:
    case Fault::kStatusNotString: return "status: missing or not a string";
    case Fault::kStatusUnknown: return "status: \"" + value + "\" is not ok, lost or not_converged";
    case Fault::kDetectorRan: return "detector_ran: not true or false";
    case Fault::kFitNotObject: return "fit: not an object";
    case Fault::kFitResidual: return "fit.residual: not a number";
    case Fault::kFitIterations: return "fit.iterations: not an integer";
    case Fault::kFitSource: return "fit.source: not \"aam\" or \"dlib\"";
    case Fault::kLandmarksMissing:
    case Fault::kLandmarksNotArray: return "landmarks: missing or not an array";
    case Fault::kLandmarksCount:
      return "landmarks: expected " + std::to_string(kNumLandmarks) + " [x, y] points, got " +
             std::to_string(count);
    case Fault::kLandmarkNotPoint: return "landmarks: point " + i + " is not [x, y]";
    case Fault::kLandmarkNotFinite: return "landmarks: point " + i + " is not finite";
    case Fault::kPose:
      return value.empty() ? "pose: missing or not an object"
                           : "pose." + value + ": missing or not a number";
    case Fault::kAppearanceNotArray: return "appearance: not an array";
    case Fault::kAppearanceValue: return "appearance: value " + i + " is not a number";
  }
  return "unreadable line";
}

std::expected<FitTraceRecord, FitTraceError> parseFitTraceLine(std::string_view line,
                                                               const FitTraceOptions& options) {
  const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return fault(Fault::kNotJson);
  if (!j.is_object()) return fault(Fault::kNotObject);
  FitTraceRecord rec;
  for (Eigen::Vector2d& p : rec.landmarks) p.setZero();  // Eigen does not zero on construction
  FaceFit& fit = rec.fit;

  if (auto seq = j.find("seq"); seq != j.end() || options.requireSeq) {
    if (seq == j.end() || !seq->is_number_integer()) return fault(Fault::kSeqMissing);
    fit.seq = seq->get<int64_t>();
    if (fit.seq < 0) return fault(Fault::kSeqNegative, fit.seq);
    rec.hasSeq = true;
  }
  auto ts = j.find("ts_us");
  if (ts == j.end()) return fault(Fault::kTimestampMissing);
  if (!ts->is_number_integer()) return fault(Fault::kTimestampNotInteger);
  fit.timestampUs = ts->get<int64_t>();

  auto status = j.find("status");
  if (status == j.end()) return fault(Fault::kStatusMissing);
  if (!status->is_string()) return fault(Fault::kStatusNotString, 0, 0, status->dump());
  const std::string s = status->get<std::string>();
  if (s == "ok") fit.status = FitStatus::kOk;
  else if (s == "lost") fit.status = FitStatus::kLost;
  else if (s == "not_converged") fit.status = FitStatus::kNotConverged;
  else return fault(Fault::kStatusUnknown, 0, 0, s);

  if (auto it = j.find("detector_ran"); it != j.end()) {
    if (!it->is_boolean()) return fault(Fault::kDetectorRan);
    fit.detectorRan = it->get<bool>();
  }
  if (auto it = j.find("fit"); it != j.end()) {
    if (!it->is_object()) return fault(Fault::kFitNotObject);
    if (auto r = it->find("residual"); r != it->end()) {
      if (!r->is_number()) return fault(Fault::kFitResidual);
      fit.residual = r->get<float>();
    }
    if (auto n = it->find("iterations"); n != it->end()) {
      if (!n->is_number_integer()) return fault(Fault::kFitIterations);
      fit.iterations = n->get<int>();
    }
    if (auto src = it->find("source"); src != it->end()) {
      const std::string v = src->is_string() ? src->get<std::string>() : "";
      if (v == "aam") fit.source = FitSource::kAam;
      else if (v == "dlib") fit.source = FitSource::kDlib;
      else return fault(Fault::kFitSource);
    }
  }
  if (!fit.ok()) return rec;  // the writer keeps landmarks, pose and appearance for ok frames

  auto landmarks = j.find("landmarks");
  if (landmarks == j.end()) return fault(Fault::kLandmarksMissing);
  if (!landmarks->is_array()) return fault(Fault::kLandmarksNotArray);
  if (landmarks->size() != static_cast<size_t>(kNumLandmarks))
    return fault(Fault::kLandmarksCount, 0, static_cast<int64_t>(landmarks->size()));
  for (int i = 0; i < kNumLandmarks; ++i) {
    const json& p = (*landmarks)[static_cast<size_t>(i)];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      return fault(Fault::kLandmarkNotPoint, i);
    rec.landmarks[i] = {p[0].get<double>(), p[1].get<double>()};
    if (!rec.landmarks[i].allFinite()) return fault(Fault::kLandmarkNotFinite, i);
    fit.landmarksPx[i] = {p[0].get<float>(), p[1].get<float>()};
  }
  auto pose = j.find("pose");
  if (pose != j.end() || options.requirePose) {
    if (pose == j.end() || !pose->is_object()) return fault(Fault::kPose);
    for (auto [key, out] : {std::pair{"yaw", &fit.headPose.yawDeg},
                            std::pair{"pitch", &fit.headPose.pitchDeg},
                            std::pair{"roll", &fit.headPose.rollDeg}}) {
      auto v = pose->find(key);
      if (v == pose->end() || !v->is_number()) return fault(Fault::kPose, 0, 0, key);
      *out = v->get<float>();
    }
  }
  if (auto a = j.find("appearance"); a != j.end()) {
    if (!a->is_array()) return fault(Fault::kAppearanceNotArray);
    fit.appearance.resize(static_cast<Eigen::Index>(a->size()));
    for (size_t i = 0; i < a->size(); ++i) {
      if (!(*a)[i].is_number()) return fault(Fault::kAppearanceValue, static_cast<int64_t>(i));
      fit.appearance(static_cast<Eigen::Index>(i)) = (*a)[i].get<float>();
    }
  }
  return rec;
}

core::Result<FitTrace> readFitTrace(const std::string& path, const FitTraceOptions& options,
                                    const FitTraceCheck& check) {
  auto lines = core::readCompleteLines(path);
  if (!lines) return std::unexpected(lines.error());
  FitTrace out;
  out.tornBytes = lines->tornBytes;
  out.records.reserve(lines->lines.size());
  for (size_t i = 0; i < lines->lines.size(); ++i) {
    const std::string where = path + ": line " + std::to_string(i + 1) + ": ";
    auto rec = parseFitTraceLine(lines->lines[i], options);
    if (!rec) return core::fail(where + rec.error().message());
    if (check)
      if (std::string e = check(*rec, i + 1); !e.empty()) return core::fail(where + e);
    out.records.push_back(std::move(*rec));
  }
  return out;
}

}  // namespace mimic::analysis
