#include "capture/session_format.h"

#include <nlohmann/json.hpp>

namespace mimic::capture {

using nlohmann::json;

std::string sessionJson(const SessionInfo& info) {
  json j;
  j["format"] = "mimic-session";
  j["version"] = kSessionFormatVersion;
  j["mimic_version"] = info.mimicVersion;
  j["source"] = info.source;
  j["device"] = info.device;
  j["pixel_format"] = info.pixelFormat;
  j["width"] = info.width;
  j["height"] = info.height;
  j["fps"] = info.fps;
  j["jpeg_quality"] = info.jpegQuality;
  j["frames"] = kSessionFrames;
  j["timestamps"] = kSessionTimestamps;
  j["trace"] = kSessionTrace;
  j["complete"] = info.complete;
  if (info.complete) j["frame_count"] = info.frameCount;
  return j.dump(2) + "\n";
}

core::Result<SessionInfo> parseSessionJson(const std::string& text, const std::string& path) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return core::fail(path + ": not valid JSON");
  if (j.value("format", json()) != "mimic-session")
    return core::fail(path + ": not a mimic session (format is not \"mimic-session\")");
  const json version = j.value("version", json());
  if (!version.is_number_integer() || version.get<int>() != kSessionFormatVersion)
    return core::fail(path + ": unsupported session version " + version.dump() + " (expected " +
                      std::to_string(kSessionFormatVersion) + ")");
  auto number = [&](const char* key) -> core::Result<double> {
    const json v = j.value(key, json());
    if (!v.is_number()) return core::fail(path + ": " + key + ": missing or not a number");
    return v.get<double>();
  };
  auto text_ = [&](const char* key) {
    const json v = j.value(key, json());
    return v.is_string() ? v.get<std::string>() : std::string();
  };
  SessionInfo info;
  info.mimicVersion = text_("mimic_version");
  info.source = text_("source");
  info.device = text_("device");
  info.pixelFormat = text_("pixel_format");
  auto width = number("width");
  if (!width) return std::unexpected(width.error());
  auto height = number("height");
  if (!height) return std::unexpected(height.error());
  auto fps = number("fps");
  if (!fps) return std::unexpected(fps.error());
  info.width = static_cast<int>(*width);
  info.height = static_cast<int>(*height);
  info.fps = *fps;
  const json quality = j.value("jpeg_quality", json(95));
  info.jpegQuality = quality.is_number_integer() ? quality.get<int>() : 95;
  info.complete = j.value("complete", json(false)) == true;
  if (info.complete) {
    const json count = j.value("frame_count", json());
    if (!count.is_number_integer() || count.get<int64_t>() < 0)
      return core::fail(path + ": frame_count: missing or not a count (the session is complete)");
    info.frameCount = count.get<int64_t>();
  }
  return info;
}

}  // namespace mimic::capture
