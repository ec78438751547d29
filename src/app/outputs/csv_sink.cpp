#include "app/outputs/csv_sink.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "avatar/model/arkit_names.h"

namespace mimic::app {

const std::array<std::string_view, 52> kLiveLinkFaceColumns = {
    "EyeBlinkLeft",      "EyeLookDownLeft",    "EyeLookInLeft",      "EyeLookOutLeft",
    "EyeLookUpLeft",     "EyeSquintLeft",      "EyeWideLeft",        "EyeBlinkRight",
    "EyeLookDownRight",  "EyeLookInRight",     "EyeLookOutRight",    "EyeLookUpRight",
    "EyeSquintRight",    "EyeWideRight",       "JawForward",         "JawRight",
    "JawLeft",           "JawOpen",            "MouthClose",         "MouthFunnel",
    "MouthPucker",       "MouthRight",         "MouthLeft",          "MouthSmileLeft",
    "MouthSmileRight",   "MouthFrownLeft",     "MouthFrownRight",    "MouthDimpleLeft",
    "MouthDimpleRight",  "MouthStretchLeft",   "MouthStretchRight",  "MouthRollLower",
    "MouthRollUpper",    "MouthShrugLower",    "MouthShrugUpper",    "MouthPressLeft",
    "MouthPressRight",   "MouthLowerDownLeft", "MouthLowerDownRight", "MouthUpperUpLeft",
    "MouthUpperUpRight", "BrowDownLeft",       "BrowDownRight",      "BrowInnerUp",
    "BrowOuterUpLeft",   "BrowOuterUpRight",   "CheekPuff",          "CheekSquintLeft",
    "CheekSquintRight",  "NoseSneerLeft",      "NoseSneerRight",     "TongueOut",
};

namespace {

constexpr int kFps = 60;  // Live Link Face's timecode rate

}  // namespace

std::string liveLinkFaceHeader() {
  std::string h = "Timecode,BlendShapeCount";
  for (std::string_view c : kLiveLinkFaceColumns) h.append(",").append(c);
  h += ",HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,"
       "RightEyePitch,RightEyeRoll";
  return h;
}

std::string liveLinkFaceTimecode(int64_t us) {
  if (us < 0) us = 0;
  // Thousandths of a frame since 0, rounded to the nearest (a carry moves into the frame and the
  // second): the timecode is within half a thousandth of a frame (8.3 us) of the time.
  const int64_t perSecond = kFps * 1000;
  const int64_t thousandths = (us * perSecond + 500000) / 1000000;
  const int64_t totalSeconds = thousandths / perSecond;
  const int64_t frame = thousandths % perSecond / 1000, milli = thousandths % 1000;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld:%02lld.%03lld",
                static_cast<long long>(totalSeconds / 3600),
                static_cast<long long>(totalSeconds / 60 % 60),
                static_cast<long long>(totalSeconds % 60), static_cast<long long>(frame),
                static_cast<long long>(milli));
  return buf;
}

std::optional<int64_t> parseLiveLinkFaceTimecode(std::string_view t) {
  long long h = 0, m = 0, s = 0, f = 0, milli = 0;
  int used = 0;
  const std::string text(t);
  if (std::sscanf(text.c_str(), "%lld:%lld:%lld:%lld.%3lld%n", &h, &m, &s, &f, &milli, &used) != 5 ||
      used != static_cast<int>(text.size()) || m >= 60 || s >= 60 || f >= kFps || h < 0 || m < 0 ||
      s < 0 || f < 0 || milli < 0)
    return std::nullopt;
  const int64_t seconds = (h * 60 + m) * 60 + s;
  // The frame and its thousandths back to microseconds (rounded to the nearest).
  const int64_t withinUs = ((f * 1000 + milli) * 1000000 + kFps * 1000 / 2) / (kFps * 1000);
  return seconds * 1000000 + withinUs;
}

core::Result<std::unique_ptr<CsvSink>> CsvSink::open(const std::string& path) {
  auto file = core::AppendFile::open(path, {.truncate = true});
  if (!file) return std::unexpected(core::Error{"--export-csv: " + file.error().message});
  std::unique_ptr<CsvSink> sink(new CsvSink(std::move(*file), "CSV " + path));
  for (size_t c = 0; c < kLiveLinkFaceColumns.size(); ++c) {
    const auto arkit = avatar::canonicalArkitName(kLiveLinkFaceColumns[c]);
    // Every column is an ARKit name (csv_export_test holds it).
    sink->arkitIndex_[c] = arkit ? avatar::arkitIndex(*arkit) : -1;
  }
  if (auto ok = sink->file_.append(liveLinkFaceHeader() + "\n"); !ok)
    return std::unexpected(ok.error());
  sink->row_.reserve(1024);
  return sink;
}

namespace {

void appendNumber(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  out.push_back(',');
  out.append(buf, r.ptr);
}

}  // namespace

core::Result<void> CsvSink::write(const SinkFrame& frame) {
  row_.clear();
  row_ += liveLinkFaceTimecode(frame.timestampUs);  // short: within the small-string buffer
  row_ += ",61";
  for (size_t c = 0; c < arkitIndex_.size(); ++c)
    appendNumber(row_, arkitIndex_[c] >= 0 ? frame.arkit[arkitIndex_[c]] : 0.f);
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  const avatar::HeadRotation& head = frame.pose->head;
  appendNumber(row_, head.yawDeg * kRad);
  appendNumber(row_, head.pitchDeg * kRad);
  appendNumber(row_, head.rollDeg * kRad);
  for (int k = 0; k < 6; ++k) appendNumber(row_, 0.0);  // eyes: no gaze yet
  row_ += '\n';
  return file_.append(row_);
}

core::Result<void> CsvSink::finish() { return file_.close(); }

}  // namespace mimic::app
