#include "app/trace_writer.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

namespace mimic::app {
namespace {

// Appends `text` as a JSON string literal (quotes, backslashes and control characters escaped).
void appendJsonString(std::string_view text, std::string& out) {
  out += '"';
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      out += esc;
    } else {
      out += ch;
    }
  }
  out += '"';
}

}  // namespace

core::Result<TraceWriter> TraceWriter::open(const std::string& path) {
  std::FILE* file = std::fopen((path + ".partial").c_str(), "wb");
  if (!file) return core::fail(path + ": cannot write trace: " + std::strerror(errno));
  return TraceWriter(path, file);
}

TraceWriter::TraceWriter(TraceWriter&& other) noexcept
    : path_(std::move(other.path_)), file_(other.file_) {
  other.file_ = nullptr;
}

TraceWriter::~TraceWriter() {
  if (file_) {
    std::fclose(file_);
    std::error_code ignored;
    std::filesystem::remove(path_ + ".partial", ignored);
  }
}

void TraceWriter::write(const analysis::FaceFit& face, const core::StageTimings& timings,
                        const Manifold* manifold, const Avatar* avatar) {
  // Hand-formatted (not a JSON DOM) to stay allocation-free per frame; the fields are numbers
  // and fixed words, so no escaping is needed.
  char buf[96];
  line_.clear();
  line_ += "{\"seq\":";
  line_ += std::to_string(face.seq);
  line_ += ",\"ts_us\":";
  line_ += std::to_string(face.timestampUs);
  const bool ok = face.ok();
  line_ += ",\"status\":\"";
  line_ += analysis::toString(face.status);
  line_ += "\",\"landmarks\":[";
  if (ok) {
    for (int i = 0; i < analysis::kNumLandmarks; ++i) {
      std::snprintf(buf, sizeof buf, "%s[%.2f,%.2f]", i ? "," : "", face.landmarksPx[i].x,
                    face.landmarksPx[i].y);
      line_ += buf;
    }
  }
  line_ += "],\"detector_ran\":";
  line_ += face.detectorRan ? "true" : "false";
  if (ok) {
    std::snprintf(buf, sizeof buf, ",\"pose\":{\"yaw\":%.2f,\"pitch\":%.2f,\"roll\":%.2f}",
                  face.headPose.yawDeg, face.headPose.pitchDeg, face.headPose.rollDeg);
    line_ += buf;
    if (face.appearance.size() > 0) {
      line_ += ",\"appearance\":[";
      for (Eigen::Index i = 0; i < face.appearance.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s%.5g", i ? "," : "", face.appearance(i));
        line_ += buf;
      }
      line_ += "]";
    }
  }
  std::snprintf(buf, sizeof buf, ",\"fit\":{\"residual\":%.4f,\"iterations\":%d,\"source\":\"%s\"}",
                std::isfinite(face.residual) ? face.residual : -1.f, face.iterations,
                analysis::toString(face.source));
  line_ += buf;
  line_ += ",\"timings_us\":{";
  bool first = true;
  for (const auto& entry : timings) {
    std::snprintf(buf, sizeof buf, "%s\"%s\":%lld", first ? "" : ",", entry.stage,
                  static_cast<long long>(entry.micros));
    line_ += buf;
    first = false;
  }
  line_ += "}";
  if (manifold) {
    if (!manifold->valid) {
      line_ += ",\"manifold\":null";
    } else {
      std::snprintf(buf, sizeof buf, ",\"manifold\":{\"point\":[%.4f,%.4f],\"radius\":%.4f,",
                    manifold->x, manifold->y, manifold->radius);
      line_ += buf;
      std::snprintf(buf, sizeof buf, "\"nearest\":%d,\"label\":", manifold->nearest);
      line_ += buf;
      appendJsonString(manifold->label, line_);  // labels are user-editable
      std::snprintf(buf, sizeof buf, ",\"error\":%.4f}", manifold->error);
      line_ += buf;
    }
  }
  if (avatar) {
    line_ += ",\"avatar\":{\"drive\":\"";
    line_ += avatar->drive;
    line_ += "\",\"weights\":{";
    for (size_t i = 0; i < avatar->weights.size() && i < avatar->names.size(); ++i) {
      if (i) line_ += ',';
      appendJsonString(avatar->names[i], line_);  // morph names come from the glTF file
      std::snprintf(buf, sizeof buf, ":%.4f", avatar->weights[i]);
      line_ += buf;
    }
    std::snprintf(buf, sizeof buf, "},\"head\":{\"yaw\":%.2f,\"pitch\":%.2f,\"roll\":%.2f}}",
                  avatar->yawDeg, avatar->pitchDeg, avatar->rollDeg);
    line_ += buf;
  }
  line_ += "}\n";
  std::fwrite(line_.data(), 1, line_.size(), file_);
}

core::Result<void> TraceWriter::finish() {
  if (!file_) return core::fail(path_ + ": trace already finished");
  const bool flushed = std::fflush(file_) == 0;
  std::fclose(file_);
  file_ = nullptr;
  const std::string partial = path_ + ".partial";
  if (!flushed) {
    std::filesystem::remove(partial);
    return core::fail(path_ + ": cannot write trace (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(partial, path_, ec);
  if (ec) return core::fail(path_ + ": cannot move trace into place: " + ec.message());
  return {};
}

}  // namespace mimic::app
