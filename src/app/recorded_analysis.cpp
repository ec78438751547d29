#include "app/recorded_analysis.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "core/atomic_file.h"

namespace mimic::app {

namespace {

using nlohmann::json;

// A line's fields into `fit`; an error message without the "<path>: line N: " prefix.
std::string parseLine(const json& j, analysis::FaceFit& fit) {
  if (!j.is_object()) return "not a JSON object";
  auto integer = [&](const char* key, int64_t& out) -> std::string {
    auto it = j.find(key);
    if (it == j.end() || !it->is_number_integer()) return std::string(key) + ": missing or not an integer";
    out = it->get<int64_t>();
    return {};
  };
  if (std::string e = integer("seq", fit.seq); !e.empty()) return e;
  if (fit.seq < 0) return "seq: " + std::to_string(fit.seq) + " is negative";
  if (std::string e = integer("ts_us", fit.timestampUs); !e.empty()) return e;

  auto status = j.find("status");
  if (status == j.end() || !status->is_string()) return "status: missing or not a string";
  const std::string s = status->get<std::string>();
  if (s == "ok") fit.status = analysis::FitStatus::kOk;
  else if (s == "lost") fit.status = analysis::FitStatus::kLost;
  else if (s == "not_converged") fit.status = analysis::FitStatus::kNotConverged;
  else return "status: \"" + s + "\" is not ok, lost or not_converged";

  if (auto it = j.find("detector_ran"); it != j.end()) {
    if (!it->is_boolean()) return "detector_ran: not true or false";
    fit.detectorRan = it->get<bool>();
  }
  if (auto it = j.find("fit"); it != j.end()) {
    if (!it->is_object()) return "fit: not an object";
    if (auto r = it->find("residual"); r != it->end()) {
      if (!r->is_number()) return "fit.residual: not a number";
      fit.residual = r->get<float>();
    }
    if (auto n = it->find("iterations"); n != it->end()) {
      if (!n->is_number_integer()) return "fit.iterations: not an integer";
      fit.iterations = n->get<int>();
    }
    if (auto src = it->find("source"); src != it->end()) {
      const std::string v = src->is_string() ? src->get<std::string>() : "";
      if (v == "aam") fit.source = analysis::FitSource::kAam;
      else if (v == "dlib") fit.source = analysis::FitSource::kDlib;
      else return "fit.source: not \"aam\" or \"dlib\"";
    }
  }
  if (!fit.ok()) return {};  // the writer keeps landmarks, pose and appearance for ok frames

  auto landmarks = j.find("landmarks");
  if (landmarks == j.end() || !landmarks->is_array()) return "landmarks: missing or not an array";
  if (landmarks->size() != static_cast<size_t>(analysis::kNumLandmarks))
    return "landmarks: expected " + std::to_string(analysis::kNumLandmarks) +
           " [x, y] points, got " + std::to_string(landmarks->size());
  for (int i = 0; i < analysis::kNumLandmarks; ++i) {
    const json& p = (*landmarks)[static_cast<size_t>(i)];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      return "landmarks: point " + std::to_string(i) + " is not [x, y]";
    fit.landmarksPx[i] = {p[0].get<float>(), p[1].get<float>()};
  }
  auto pose = j.find("pose");
  if (pose == j.end() || !pose->is_object()) return "pose: missing or not an object";
  for (auto [key, out] : {std::pair{"yaw", &fit.headPose.yawDeg},
                          std::pair{"pitch", &fit.headPose.pitchDeg},
                          std::pair{"roll", &fit.headPose.rollDeg}}) {
    auto v = pose->find(key);
    if (v == pose->end() || !v->is_number()) return std::string("pose.") + key + ": missing or not a number";
    *out = v->get<float>();
  }
  if (auto a = j.find("appearance"); a != j.end()) {
    if (!a->is_array()) return "appearance: not an array";
    fit.appearance.resize(static_cast<Eigen::Index>(a->size()));
    for (size_t i = 0; i < a->size(); ++i) {
      if (!(*a)[i].is_number()) return "appearance: value " + std::to_string(i) + " is not a number";
      fit.appearance(static_cast<Eigen::Index>(i)) = (*a)[i].get<float>();
    }
  }
  return {};
}

}  // namespace

core::Result<RecordedAnalysis> RecordedAnalysis::load(const std::string& tracePath) {
  auto lines = core::readCompleteLines(tracePath);
  if (!lines) return std::unexpected(lines.error());
  RecordedAnalysis out;
  out.path_ = tracePath;
  out.tornBytes_ = lines->tornBytes;
  out.fits_.reserve(lines->lines.size());
  std::unordered_map<int64_t, size_t> lineOfSeq;  // 1-based line of each seq
  size_t appearanceLine = 0;
  for (size_t i = 0; i < lines->lines.size(); ++i) {
    const std::string where = tracePath + ": line " + std::to_string(i + 1) + ": ";
    const json j = json::parse(lines->lines[i], nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return core::fail(where + "not valid JSON");
    analysis::FaceFit fit;
    if (std::string e = parseLine(j, fit); !e.empty()) return core::fail(where + e);
    if (auto [it, fresh] = lineOfSeq.emplace(fit.seq, i + 1); !fresh)
      return core::fail(where + "seq " + std::to_string(fit.seq) + " appears twice (first on line " +
                        std::to_string(it->second) + ")");
    if (fit.ok()) ++out.okFrames_;
    if (const auto n = static_cast<int>(fit.appearance.size()); n > 0) {
      if (appearanceLine == 0) {
        out.appearanceSize_ = n;
        appearanceLine = i + 1;
      } else if (n != out.appearanceSize_) {
        return core::fail(where + "appearance has " + std::to_string(n) + " values, line " +
                          std::to_string(appearanceLine) + "'s has " +
                          std::to_string(out.appearanceSize_));
      }
    }
    out.fits_.push_back(std::move(fit));
  }
  std::sort(out.fits_.begin(), out.fits_.end(),
            [](const analysis::FaceFit& a, const analysis::FaceFit& b) { return a.seq < b.seq; });
  return out;
}

const analysis::FaceFit* RecordedAnalysis::find(int64_t seq) const {
  auto it = std::lower_bound(fits_.begin(), fits_.end(), seq,
                             [](const analysis::FaceFit& f, int64_t s) { return f.seq < s; });
  return it != fits_.end() && it->seq == seq ? &*it : nullptr;
}

}  // namespace mimic::app
