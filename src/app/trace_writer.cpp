#include "app/trace_writer.h"

#include <cmath>
#include <cstdio>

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
  auto file = core::AtomicFile::open(path);
  if (!file) return std::unexpected(file.error());
  TraceWriter writer(path);
  writer.atomic_.emplace(std::move(*file));
  return writer;
}

core::Result<TraceWriter> TraceWriter::openAppend(const std::string& path) {
  auto file = core::AppendFile::open(path, {.truncate = true});
  if (!file) return std::unexpected(file.error());
  TraceWriter writer(path);
  writer.append_.emplace(std::move(*file));
  return writer;
}

void TraceWriter::write(const analysis::FaceFit& face, const core::StageTimings& timings,
                        const Manifold* manifold, const avatar::AvatarPose* avatar,
                        const Times* times) {
  // Hand-formatted (not a JSON DOM) to stay allocation-free per frame; the fields are numbers
  // and fixed words, so no escaping is needed.
  char buf[160];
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
      std::snprintf(buf, sizeof buf, "%s[%.2f,%.2f]", i ? "," : "", face.landmarksPx[i].x(),
                    face.landmarksPx[i].y());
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
    line_ += avatar::toString(avatar->drive);
    line_ += "\",\"weights\":{";
    for (size_t i = 0; i < avatar->weights.size() && i < names_.size(); ++i) {
      if (i) line_ += ',';
      appendJsonString(names_[i], line_);  // morph names come from the glTF file
      std::snprintf(buf, sizeof buf, ":%.4f", avatar->weights[i]);
      line_ += buf;
    }
    std::snprintf(buf, sizeof buf, "},\"head\":{\"yaw\":%.2f,\"pitch\":%.2f,\"roll\":%.2f}",
                  avatar->head.yawDeg, avatar->head.pitchDeg, avatar->head.rollDeg);
    line_ += buf;
    if (avatar->react) {
      line_ += ",\"reaction\":";
      appendJsonString(avatar->reaction, line_);  // rule names come from the user's file
    }
    line_ += '}';
  }
  if (times) {
    std::snprintf(buf, sizeof buf, ",\"times_us\":{\"capture\":%lld,\"arrival\":%lld,",
                  static_cast<long long>(times->captureUs), static_cast<long long>(times->arrivalUs));
    line_ += buf;
    std::snprintf(buf, sizeof buf, "\"analysed\":%lld,\"displayed\":%lld},\"latency_us\":%lld",
                  static_cast<long long>(times->analysedUs),
                  static_cast<long long>(times->displayedUs),
                  static_cast<long long>(times->latencyUs));
    line_ += buf;
  }
  line_ += "}\n";
  if (error_ || finished_) return;
  auto written = atomic_ ? atomic_->write(line_) : append_->append(line_);
  if (!written) error_ = written.error();
}

core::Result<void> TraceWriter::finish() {
  if (finished_) return core::fail(path_ + ": trace already finished");
  finished_ = true;
  if (error_) {
    if (atomic_) atomic_->abandon();
    return std::unexpected(*error_);
  }
  return atomic_ ? atomic_->commit() : append_->close();
}

}  // namespace mimic::app
