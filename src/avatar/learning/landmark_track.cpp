#include "avatar/learning/landmark_track.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace mimic::avatar {

size_t LandmarkTrack::okCount() const {
  return static_cast<size_t>(std::count(ok.begin(), ok.end(), uint8_t{1}));
}

namespace {

std::string where(const std::string& source, size_t line) {
  return source + ":" + std::to_string(line) + ": ";
}

}  // namespace

core::Result<LandmarkTrack> parseLandmarkTrack(std::istream& in, const std::string& source) {
  LandmarkTrack track;
  track.name = std::filesystem::path(source).stem().string();
  std::string text;
  size_t lineNo = 0;
  while (std::getline(in, text)) {
    ++lineNo;
    if (std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); }))
      continue;  // tolerate blank lines (e.g. a trailing newline pair)
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return core::fail(where(source, lineNo) + "not a JSON object");
    if (!j.is_object()) return core::fail(where(source, lineNo) + "not a JSON object");
    const auto ts = j.find("ts_us");
    if (ts == j.end()) return core::fail(where(source, lineNo) + "missing \"ts_us\"");
    if (!ts->is_number_integer())
      return core::fail(where(source, lineNo) + "\"ts_us\" is not an integer");
    const int64_t tsUs = ts->get<int64_t>();
    if (!track.timestampsUs.empty() && tsUs <= track.timestampsUs.back())
      return core::fail(where(source, lineNo) + "\"ts_us\" " + std::to_string(tsUs) +
                        " is not after the previous frame's " +
                        std::to_string(track.timestampsUs.back()));
    const auto status = j.find("status");
    if (status == j.end()) return core::fail(where(source, lineNo) + "missing \"status\"");
    if (!status->is_string() ||
        (*status != "ok" && *status != "lost" && *status != "not_converged"))
      return core::fail(where(source, lineNo) +
                        "\"status\" must be \"ok\", \"lost\" or \"not_converged\", got " +
                        status->dump());
    const bool ok = *status == "ok";
    Shape68 shape;
    for (auto& p : shape) p.setZero();
    if (ok) {
      const auto lm = j.find("landmarks");
      if (lm == j.end()) return core::fail(where(source, lineNo) + "missing \"landmarks\"");
      if (!lm->is_array() || lm->size() != static_cast<size_t>(kMarkers))
        return core::fail(where(source, lineNo) + "\"landmarks\" must hold " +
                          std::to_string(kMarkers) + " points, got " +
                          (lm->is_array() ? std::to_string(lm->size()) : std::string("none")));
      for (int i = 0; i < kMarkers; ++i) {
        const auto& p = (*lm)[i];
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          return core::fail(where(source, lineNo) + "landmark " + std::to_string(i) +
                            " is not [x,y]");
        shape[i] = {p[0].get<double>(), p[1].get<double>()};
        if (!shape[i].allFinite())
          return core::fail(where(source, lineNo) + "landmark " + std::to_string(i) +
                            " is not finite");
      }
    }
    track.timestampsUs.push_back(tsUs);
    track.ok.push_back(ok ? 1 : 0);
    track.landmarksPx.push_back(shape);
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
