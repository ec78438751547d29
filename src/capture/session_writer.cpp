#include "capture/session_writer.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

namespace mimic::capture {

namespace fs = std::filesystem;

core::Result<SessionWriter> SessionWriter::create(const std::string& dir, SessionInfo info,
                                                  Options options) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return core::fail(dir + ": cannot create folder (" + ec.message() + ")");
  const std::string json = dir + "/" + kSessionJson;
  if (fs::exists(json, ec))
    return core::fail(dir + ": already holds a session (session.json): record into a new folder");
  info.jpegQuality = options.jpegQuality;
  info.complete = false;
  info.frameCount = -1;
  // The logs start empty (a folder with stray files from an aborted attempt is reused).
  const core::AppendFile::Options logOptions{.truncate = true, .syncEvery = options.syncEvery};
  auto frames = core::AppendFile::open(dir + "/" + kSessionFrames, logOptions);
  if (!frames) return std::unexpected(frames.error());
  auto timestamps = core::AppendFile::open(dir + "/" + kSessionTimestamps, logOptions);
  if (!timestamps) return std::unexpected(timestamps.error());
  if (auto header = timestamps->append(std::string(kSessionTimestampsHeader) + "\n"); !header)
    return std::unexpected(header.error());
  // session.json last: a folder holding one is a session whose logs exist.
  if (auto written = core::writeFileAtomic(json, sessionJson(info)); !written)
    return std::unexpected(written.error());
  return SessionWriter(dir, std::move(info), options, std::move(*frames), std::move(*timestamps));
}

core::Result<void> SessionWriter::write(const Frame& frame) {
  if (finished_) return core::fail(dir_ + ": session already finished");
  if (!cv::imencode(".jpg", frame.bgr, jpeg_, {cv::IMWRITE_JPEG_QUALITY, options_.jpegQuality}))
    return core::fail(dir_ + "/" + kSessionFrames + ": cannot encode frame " +
                      std::to_string(frame.seq) + " as JPEG");
  const int64_t offset = frames_log_.size();
  if (auto w = frames_log_.append({reinterpret_cast<const char*>(jpeg_.data()), jpeg_.size()}); !w)
    return w;
  line_.clear();
  line_ += std::to_string(frame.seq);
  line_ += ',';
  line_ += std::to_string(frame.timestampUs);
  line_ += ',';
  line_ += std::to_string(frame.arrivalUs);
  line_ += ',';
  line_ += std::to_string(offset);
  line_ += ',';
  line_ += std::to_string(jpeg_.size());
  line_ += '\n';
  if (auto w = timestamps_log_.append(line_); !w) return w;
  ++frames_;
  return {};
}

core::Result<void> SessionWriter::finish() {
  if (finished_) return core::fail(dir_ + ": session already finished");
  finished_ = true;
  if (auto closed = frames_log_.close(); !closed) return closed;
  if (auto closed = timestamps_log_.close(); !closed) return closed;
  info_.complete = true;
  info_.frameCount = frames_;
  return core::writeFileAtomic(dir_ + "/" + kSessionJson, sessionJson(info_));
}

}  // namespace mimic::capture
