#include "capture/session_source.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <utility>

#include "core/atomic_file.h"

namespace mimic::capture {
namespace {

namespace fs = std::filesystem;

// "seq,capture_us,arrival_us,offset,bytes" with nothing else on the line.
bool parseEntry(const std::string& line, SessionFrameEntry& e) {
  long long v[5];
  int used = 0;
  if (std::sscanf(line.c_str(), "%lld,%lld,%lld,%lld,%lld%n", &v[0], &v[1], &v[2], &v[3], &v[4],
                  &used) != 5 ||
      static_cast<size_t>(used) != line.size() || v[3] < 0 || v[4] <= 0)
    return false;
  e = {v[0], v[1], v[2], v[3], v[4]};
  return true;
}

// The size a JPEG's frame header (SOFn) declares, read before decoding: OpenCV would allocate
// it (a 8-byte edit can ask for gigabytes) or throw past its own limit. {0, 0} when not found.
constexpr int kMaxFrameSide = 8192;  // the largest camera.width/height mimic.toml accepts
std::pair<int, int> jpegFrameSize(const std::vector<uint8_t>& j) {
  size_t at = 2;  // after SOI
  while (at + 4 <= j.size() && j[at] == 0xFF) {
    const uint8_t marker = j[at + 1];
    const size_t length = (size_t{j[at + 2]} << 8) | j[at + 3];
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                     marker != 0xCC;
    if (sof && at + 9 <= j.size())
      return {(j[at + 7] << 8) | j[at + 8], (j[at + 5] << 8) | j[at + 6]};  // width, height
    if (marker == 0xDA || length < 2) break;  // start of scan: no frame header before it
    at += 2 + length;
  }
  return {0, 0};
}

}  // namespace

bool SessionSource::isSession(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::exists(fs::path(path) / kSessionJson, ec);
}

core::Result<std::unique_ptr<SessionSource>> SessionSource::open(const std::string& dirIn,
                                                                 Pacing pacing) {
  std::string dir = dirIn;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return core::fail(dir + ": no such folder");
  const std::string jsonPath = dir + "/" + kSessionJson;
  if (!fs::exists(jsonPath, ec)) return core::fail(dir + ": not a session (no session.json)");
  std::unique_ptr<SessionSource> s(new SessionSource(dir, pacing));
  {
    std::ifstream in(jsonPath, std::ios::binary);
    if (!in) return core::fail(jsonPath + ": cannot read (" + std::strerror(errno) + ")");
    std::stringstream text;
    text << in.rdbuf();
    auto info = parseSessionJson(text.str(), jsonPath);
    if (!info) return std::unexpected(info.error());
    s->info_ = std::move(*info);
  }

  const std::string tsPath = dir + "/" + kSessionTimestamps;
  const std::string framesPath = dir + "/" + kSessionFrames;
  auto lines = core::readCompleteLines(tsPath);
  if (!lines) return std::unexpected(lines.error());
  if (lines->lines.empty() || lines->lines[0] != kSessionTimestampsHeader) {
    if (!lines->lines.empty() || s->info_.complete)
      return core::fail(tsPath + ": line 1: expected the header \"" +
                        std::string(kSessionTimestampsHeader) + "\"");
  }
  int64_t end = 0;
  for (size_t i = 1; i < lines->lines.size(); ++i) {
    const std::string where = tsPath + ": line " + std::to_string(i + 1) + ": ";
    SessionFrameEntry e;
    if (!parseEntry(lines->lines[i], e))
      return core::fail(where + "expected seq,capture_us,arrival_us,offset,bytes (integers)");
    if (e.offset != end)
      return core::fail(where + "frame at byte " + std::to_string(e.offset) +
                        " does not follow the previous one (ends at " + std::to_string(end) + ")");
    if (!s->entries_.empty() && e.seq <= s->entries_.back().seq)
      return core::fail(where + "seq " + std::to_string(e.seq) + " does not increase (previous " +
                        std::to_string(s->entries_.back().seq) + ")");
    if (e.bytes > std::numeric_limits<int64_t>::max() - end)  // would overflow the end offset
      return core::fail(where + "frame of " + std::to_string(e.bytes) + " bytes is too large");
    end = e.offset + e.bytes;
    s->entries_.push_back(e);
  }
  const auto framesSize = fs::file_size(framesPath, ec);
  if (ec) return core::fail(framesPath + ": cannot read (" + ec.message() + ")");
  const auto have = static_cast<int64_t>(framesSize);
  const auto listed = static_cast<int64_t>(s->entries_.size());
  if (have < end)
    return core::fail(framesPath + ": holds " + std::to_string(have) + " bytes, but " +
                      kSessionTimestamps + " lists " + std::to_string(listed) +
                      " frames ending at byte " + std::to_string(end) +
                      " (frames and timestamps disagree)");
  if (s->info_.complete) {
    if (listed != s->info_.frameCount)
      return core::fail(tsPath + ": lists " + std::to_string(listed) + " frames, " + kSessionJson +
                        " says " + std::to_string(s->info_.frameCount));
    if (lines->tornBytes > 0)
      return core::fail(tsPath + ": " + std::to_string(lines->tornBytes) +
                        " bytes after the last complete line");
    if (have > end)
      return core::fail(framesPath + ": " + std::to_string(have - end) +
                        " bytes after the last frame listed in " + kSessionTimestamps + " (" +
                        std::to_string(listed) + " frames)");
  } else {
    std::string note = dir + ": the recording was not finished (killed?): recovered " +
                       std::to_string(listed) + " frames";
    std::string ignored;
    if (lines->tornBytes > 0) ignored += "a torn " + std::string(kSessionTimestamps) + " line";
    if (have > end) {
      if (!ignored.empty()) ignored += " and ";
      ignored += std::to_string(have - end) + " bytes of " + kSessionFrames +
                 " after the last listed frame";
    }
    s->recoveryNote_ = ignored.empty() ? note : note + "; ignored " + ignored;
  }
  if (s->entries_.empty()) return core::fail(dir + ": session holds no frames");
  s->frames_ = std::fopen(framesPath.c_str(), "rb");
  if (!s->frames_) return core::fail(framesPath + ": cannot read (" + std::strerror(errno) + ")");
  return s;
}

SessionSource::~SessionSource() {
  if (frames_) std::fclose(frames_);
}

core::Result<std::optional<Frame>> SessionSource::next() {
  if (pacer_.interrupted() || finished_) return std::nullopt;
  if (next_ >= entries_.size()) {
    finished_ = true;
    return std::nullopt;
  }
  const SessionFrameEntry& e = entries_[next_];
  const std::string framesPath = dir_ + "/" + kSessionFrames;
  jpeg_.resize(static_cast<size_t>(e.bytes));
  Frame frame;
  const bool read = std::fseek(frames_, static_cast<long>(e.offset), SEEK_SET) == 0 &&
                    std::fread(jpeg_.data(), 1, jpeg_.size(), frames_) == jpeg_.size();
  // A JPEG starts with SOI (FF D8); imdecode would also "decode" some truncated images.
  const bool looksJpeg = read && jpeg_.size() >= 4 && jpeg_[0] == 0xFF && jpeg_[1] == 0xD8 &&
                         jpeg_[jpeg_.size() - 2] == 0xFF && jpeg_[jpeg_.size() - 1] == 0xD9;
  const std::string which = framesPath + ": frame " + std::to_string(next_) + " (seq " +
                            std::to_string(e.seq) + ", bytes " + std::to_string(e.offset) + ".." +
                            std::to_string(e.offset + e.bytes) + ")";
  if (looksJpeg) {
    const auto [w, h] = jpegFrameSize(jpeg_);
    if (w > kMaxFrameSide || h > kMaxFrameSide) {
      finished_ = true;
      return core::fail(which + " is a " + std::to_string(w) + "x" + std::to_string(h) +
                        " JPEG, larger than " + std::to_string(kMaxFrameSide) + "x" +
                        std::to_string(kMaxFrameSide));
    }
    try {
      frame.bgr = cv::imdecode(jpeg_, cv::IMREAD_COLOR);
    } catch (const cv::Exception&) {  // e.g. a header OpenCV refuses; reported below
      frame.bgr.release();
    }
  }
  if (frame.bgr.empty() || frame.bgr.type() != CV_8UC3) {
    finished_ = true;
    return core::fail(which + " is not a decodable JPEG");
  }
  frame.seq = e.seq;
  frame.timestampUs = e.captureUs;
  const std::optional<int64_t> arrivalUs = pacer_.pace(e.captureUs);
  if (!arrivalUs) return std::nullopt;
  ++next_;
  frame.arrivalUs = *arrivalUs;
  return frame;
}

void SessionSource::interrupt() { pacer_.interrupt(); }

std::string SessionSource::describe() const {
  return dir_ + " (session of " + (info_.source.empty() ? "unknown source" : info_.source) + ", " +
         std::to_string(entries_.size()) + " frames)";
}

}  // namespace mimic::capture
