#include "app/trace_writer.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace mimic::app {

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

void TraceWriter::write(const analysis::FaceObservation& face, const core::StageTimings& timings) {
  // Hand-formatted (not a JSON DOM) to stay allocation-free per frame; the fields are numbers
  // and fixed words, so no escaping is needed.
  char buf[64];
  line_.clear();
  line_ += "{\"seq\":";
  line_ += std::to_string(face.seq);
  line_ += ",\"ts_us\":";
  line_ += std::to_string(face.timestampUs);
  const bool ok = face.status == analysis::TrackStatus::kOk;
  line_ += ok ? ",\"status\":\"ok\",\"landmarks\":[" : ",\"status\":\"lost\",\"landmarks\":[";
  if (ok) {
    for (int i = 0; i < analysis::kNumLandmarks; ++i) {
      std::snprintf(buf, sizeof buf, "%s[%.2f,%.2f]", i ? "," : "", face.landmarksPx[i].x,
                    face.landmarksPx[i].y);
      line_ += buf;
    }
  }
  line_ += "],\"detector_ran\":";
  line_ += face.detectorRan ? "true" : "false";
  line_ += ",\"timings_us\":{";
  bool first = true;
  for (const auto& entry : timings) {
    std::snprintf(buf, sizeof buf, "%s\"%s\":%lld", first ? "" : ",", entry.stage,
                  static_cast<long long>(entry.micros));
    line_ += buf;
    first = false;
  }
  line_ += "}}\n";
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
