#include "app/avatar_trace.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "capture/session_format.h"
#include "core/atomic_file.h"

namespace mimic::app {
namespace {

bool number(const nlohmann::json& o, const char* key, float& out) {
  auto it = o.find(key);
  if (it == o.end() || !it->is_number()) return false;
  out = it->get<float>();
  return true;
}

}  // namespace

core::Result<AvatarTrace> readAvatarTrace(const std::string& traceOrSession) {
  AvatarTrace out;
  out.path = std::filesystem::is_directory(traceOrSession)
                 ? (std::filesystem::path(traceOrSession) / capture::kSessionTrace).string()
                 : traceOrSession;
  auto lines = core::readCompleteLines(out.path);
  if (!lines) return std::unexpected(lines.error());
  out.tornBytes = lines->tornBytes;
  auto& t = out.track;
  const auto fail = [&](size_t line, const std::string& what) {
    return core::fail(out.path + ": line " + std::to_string(line + 1) + ": " + what);
  };
  std::vector<float> row;
  for (size_t i = 0; i < lines->lines.size(); ++i) {
    const std::string& text = lines->lines[i];
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++out.lines;
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) return fail(i, "not JSON");
    if (!j.is_object()) return fail(i, "not a JSON object");
    auto ts = j.find("ts_us");
    if (ts == j.end() || !ts->is_number_integer())
      return fail(i, "ts_us missing or not an integer");
    auto av = j.find("avatar");
    if (av == j.end() || av->is_null()) return fail(i, "no avatar weights: replay with an avatar");
    if (!av->is_object()) return fail(i, "avatar is not an object");
    auto w = av->find("weights");
    if (w == av->end() || !w->is_object())
      return fail(i, "avatar.weights missing or not an object");
    auto h = av->find("head");
    avatar::HeadRotation head;
    if (h == av->end() || !h->is_object() || !number(*h, "yaw", head.yawDeg) ||
        !number(*h, "pitch", head.pitchDeg) || !number(*h, "roll", head.rollDeg))
      return fail(i, "avatar.head missing or without numeric yaw, pitch, roll");
    if (t.timesUs.empty() && t.channels.empty()) {
      for (auto it = w->begin(); it != w->end(); ++it) t.channels.push_back(it.key());
      if (auto d = av->find("drive"); d != av->end() && d->is_string())
        out.drive = d->get<std::string>();
    }
    row.assign(t.channels.size(), 0.0f);
    for (size_t c = 0; c < t.channels.size(); ++c) {
      auto v = w->find(t.channels[c]);
      if (v == w->end()) return fail(i, "avatar weight '" + t.channels[c] + "' missing");
      if (!v->is_number()) return fail(i, "avatar weight '" + t.channels[c] + "' is not a number");
      row[c] = v->get<float>();
    }
    const int64_t us = ts->get<int64_t>();
    if (!t.timesUs.empty() && us <= t.timesUs.back()) {
      ++out.droppedRepeats;
      continue;
    }
    t.timesUs.push_back(us);
    t.weights.insert(t.weights.end(), row.begin(), row.end());
    t.head.push_back(head);
  }
  if (t.timesUs.empty()) return core::fail(out.path + ": no frames");
  return out;
}

}  // namespace mimic::app
