#include "capture/video_file_source.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>


namespace mimic::capture {
namespace {

namespace fs = std::filesystem;

bool isImageFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm" || ext == ".bmp";
}

// One integer conversion and no other '%': safe to hand to snprintf.
bool isSequencePattern(const std::string& path) {
  static const std::regex kPattern(R"(^[^%]*%0?[0-9]*d[^%]*$)");
  return std::regex_match(path, kPattern);
}

std::string formatIndex(const std::string& pattern, int index) {
  char buffer[4096];
  std::snprintf(buffer, sizeof buffer, pattern.c_str(), index);
  return buffer;
}

// Why FFmpeg could not open an MP4: its index (moov box) is written last by many encoders,
// so a file cut short, or never closed by its writer, has media data but no index at all.
std::string mp4Diagnosis(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  if (!file || ec) return {};
  auto readBe = [&](int bytes) {
    uint64_t value = 0;
    for (int i = 0; i < bytes; ++i) value = (value << 8) | uint8_t(file.get());
    return value;
  };
  bool sawFtyp = false;
  bool sawMoov = false;
  uint64_t pos = 0;
  while (pos + 8 <= size) {
    file.seekg(std::streamoff(pos));
    uint64_t boxSize = readBe(4);
    char type[5] = {};
    file.read(type, 4);
    if (!file) break;
    if (pos == 0 && std::strcmp(type, "ftyp") != 0) return {};  // not an ISO-BMFF file
    sawFtyp = true;
    if (std::strcmp(type, "moov") == 0) sawMoov = true;
    if (boxSize == 1) boxSize = readBe(8);
    if (boxSize == 0) boxSize = size - pos;  // "extends to the end of the file"
    if (boxSize < 8) break;
    pos += boxSize;
  }
  if (sawFtyp && !sawMoov) {
    return "MP4 without a moov index: the file is truncated or was never finalised";
  }
  return {};
}

int64_t sanitizedCount(double count) {
  return (std::isfinite(count) && count > 0 && count < 1e9) ? std::llround(count) : 0;
}

}  // namespace

core::Result<std::unique_ptr<VideoFileSource>> VideoFileSource::open(const std::string& path,
                                                                     Pacing pacing,
                                                                     double sequenceFps) {
  std::unique_ptr<VideoFileSource> source(new VideoFileSource(path, pacing));
  std::error_code ec;
  if (!fs::exists(path, ec) && isSequencePattern(path)) {
    if (!(sequenceFps > 0)) return core::fail(path + ": image sequence fps must be positive");
    int first = 0;
    while (first <= kMaxFirstIndex && !fs::is_regular_file(formatIndex(path, first), ec)) ++first;
    if (first > kMaxFirstIndex) {
      return core::fail(fmt::format("{}: no image matches the pattern (first index tried 0 to {})",
                                    path, kMaxFirstIndex));
    }
    std::vector<std::string> files;
    for (int i = first; fs::is_regular_file(formatIndex(path, i), ec); ++i) {
      files.push_back(formatIndex(path, i));
    }
    source->fps_ = sequenceFps;
    if (auto r = source->openSequence(std::move(files)); !r) return std::unexpected(r.error());
    return source;
  }
  if (fs::is_directory(path, ec)) {
    if (!(sequenceFps > 0)) return core::fail(path + ": image sequence fps must be positive");
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (entry.is_regular_file(ec) && isImageFile(entry.path())) {
        files.push_back(entry.path().string());
      }
    }
    if (files.empty()) {
      return core::fail(path + ": no images (.png, .jpg, .jpeg, .ppm, .bmp) in the directory");
    }
    std::sort(files.begin(), files.end());
    source->fps_ = sequenceFps;
    if (auto r = source->openSequence(std::move(files)); !r) return std::unexpected(r.error());
    return source;
  }
  if (!fs::exists(path, ec)) return core::fail(path + ": no such file");
  if (auto r = source->openVideo(); !r) return std::unexpected(r.error());
  return source;
}

VideoFileSource::~VideoFileSource() = default;

core::Result<void> VideoFileSource::openSequence(std::vector<std::string> files) {
  files_ = std::move(files);
  kind_ = "image sequence";
  expectedFrames_ = static_cast<int64_t>(files_.size());
  BgrPool::Slot& slot = pool_.acquire();
  auto decoded = readFrame(slot.image, firstTsUs_);
  if (!decoded) return std::unexpected(decoded.error());
  first_ = slot.image;
  firstLease_ = slot.lease();
  haveFirst_ = true;
  width_ = first_.cols;
  height_ = first_.rows;
  return {};
}

core::Result<void> VideoFileSource::openVideo() {
  kind_ = "video";
  if (::access(path_.c_str(), R_OK) != 0) {
    return core::fail(fmt::format("{}: cannot open as video ({})", path_, std::strerror(errno)));
  }
  bool opened = false;
  try {
    opened = capture_.open(path_, cv::CAP_FFMPEG);
  } catch (const cv::Exception&) {
    opened = false;
  }
  if (!opened || !capture_.isOpened()) {
    std::string why = mp4Diagnosis(path_);
    if (why.empty()) why = "FFmpeg found no decodable video stream";
    return core::fail(fmt::format("{}: cannot open as video ({})", path_, why));
  }
  const double fps = capture_.get(cv::CAP_PROP_FPS);
  fps_ = (std::isfinite(fps) && fps > 0 && fps < 1000) ? fps : 0;
  expectedFrames_ = sanitizedCount(capture_.get(cv::CAP_PROP_FRAME_COUNT));

  BgrPool::Slot& slot = pool_.acquire();
  auto decoded = readFrame(slot.image, firstTsUs_);
  if (!decoded) return std::unexpected(decoded.error());
  if (!*decoded) {
    if (expectedFrames_ > kFrameCountTolerance) {
      return core::fail(
          fmt::format("{}: truncated: stream ended at frame 0 of {}", path_, expectedFrames_));
    }
    return core::fail(fmt::format("{}: cannot open as video (no decodable video frame)", path_));
  }
  first_ = slot.image;
  firstLease_ = slot.lease();
  haveFirst_ = true;
  width_ = first_.cols;
  height_ = first_.rows;
  return {};
}

core::Result<bool> VideoFileSource::readFrame(cv::Mat& bgr, int64_t& timestampUs) {
  const int64_t index = delivered_ + (haveFirst_ ? 1 : 0);  // frame being decoded
  const double periodUs = 1e6 / (fps_ > 0 ? fps_ : kDefaultSequenceFps);
  if (files_.empty()) {
    if (!capture_.grab()) return false;
    const double posMs = capture_.get(cv::CAP_PROP_POS_MSEC);
    bool ok = false;
    try {
      ok = capture_.retrieve(bgr) && !bgr.empty();
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) return core::fail(fmt::format("{}: cannot decode frame {}", path_, index));
    if (bgr.type() != CV_8UC3)
      return core::fail(fmt::format("{}: frame {} is not 8-bit BGR", path_, index));
    int64_t ts = std::isfinite(posMs) ? std::llround(posMs * 1000.0) : -1;
    if (index == 0) {
      timestampUs = std::max<int64_t>(ts, 0);
    } else {
      // Non-advancing container times (see header): one nominal period after the last frame.
      timestampUs = ts > lastTsUs_ ? ts : lastTsUs_ + std::llround(periodUs);
    }
    lastTsUs_ = timestampUs;
    return true;
  }

  if (index >= static_cast<int64_t>(files_.size())) return false;
  const std::string& file = files_[size_t(index)];
  const auto total = files_.size();
  thread_local std::vector<uint8_t> bytes;  // reused: no per-frame allocation once grown
  std::ifstream in(file, std::ios::binary);
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  bool ok = in && !ec && size > 0;
  if (ok) {
    bytes.resize(size);
    ok = bool(in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)));
  }
  ok = ok && decodeImageInto(bytes.data(), size, bgr);
  if (!ok) {
    return core::fail(fmt::format("{}: cannot read image (frame {} of {})", file, index, total));
  }
  if (index > 0 && (bgr.cols != width_ || bgr.rows != height_)) {
    return core::fail(fmt::format("{}: image is {}x{}, the sequence is {}x{} (frame {} of {})",
                                  file, bgr.cols, bgr.rows, width_, height_, index, total));
  }
  timestampUs = std::llround(double(index) * periodUs);
  lastTsUs_ = timestampUs;
  return true;
}

core::Result<void> VideoFileSource::endOfVideo() {
  if (!files_.empty() || expectedFrames_ == 0) return {};
  const int64_t n = delivered_;
  const int64_t m = expectedFrames_;
  if (n >= m - kFrameCountTolerance) return {};
  // Matroska/WebM store no frame count: M is duration x fps, which a variable-rate recording (a
  // webcam that dropped frames, timestamps kept) does not reach although every frame decoded.
  // Such a stream ended normally when its last frame lies within the tolerance of its duration;
  // a truncated one stops short in time as well as in frames.
  if (fps_ > 0 && lastTsUs_ >= 0 &&
      static_cast<double>(lastTsUs_) >= (static_cast<double>(m - kFrameCountTolerance) - 1.0) * 1e6 / fps_)
    return {};
  // FFmpeg gives up at the first undecodable packet run, whether the rest of the file is
  // missing or merely damaged; a few seeks past that point tell the two apart.
  for (int k = 1; k <= 4; ++k) {
    const int64_t target = n + (m - n) * k / 5;
    if (target <= n) continue;
    bool readable = false;
    try {
      // A seek into missing data can land back on the last keyframe that exists, and grab()
      // then succeeds: only a frame whose position lies past the break counts as readable.
      readable = capture_.set(cv::CAP_PROP_POS_FRAMES, double(target)) && capture_.grab() &&
                 fps_ > 0 && capture_.get(cv::CAP_PROP_POS_MSEC) > (n + 1) * 1000.0 / fps_;
    } catch (const cv::Exception&) {
      readable = false;
    }
    if (readable) {
      return core::fail(fmt::format(
          "{}: corrupt: decoding stopped at frame {} of {}, but later frames are readable", path_,
          n, m));
    }
  }
  return core::fail(fmt::format("{}: truncated: stream ended at frame {} of {}", path_, n, m));
}

core::Result<std::optional<Frame>> VideoFileSource::next() {
  if (pacer_.interrupted() || finished_) return std::nullopt;
  Frame frame;
  if (haveFirst_) {
    frame.bgr = first_;
    frame.lease = std::move(firstLease_);
    frame.timestampUs = firstTsUs_;
    first_.release();  // the pool's slot becomes free once the consumer drops the frame
    haveFirst_ = false;
  } else {
    BgrPool::Slot& slot = pool_.acquire();
    auto decoded = readFrame(slot.image, frame.timestampUs);
    if (!decoded || !*decoded) {
      finished_ = true;
      if (!decoded) return std::unexpected(decoded.error());
      if (auto end = endOfVideo(); !end) return std::unexpected(end.error());
      return std::nullopt;
    }
    frame.bgr = slot.image;
    frame.lease = slot.lease();
  }
  frame.seq = delivered_;
  const std::optional<int64_t> arrivalUs = pacer_.pace(frame.timestampUs);
  if (!arrivalUs) return std::nullopt;
  ++delivered_;
  frame.arrivalUs = *arrivalUs;
  return frame;
}

void VideoFileSource::interrupt() { pacer_.interrupt(); }

std::string VideoFileSource::describe() const {
  return fmt::format("{} ({}, {}x{}, {:g} fps, {} frames)", path_, kind_, width_, height_, fps_,
                     expectedFrames_);
}

}  // namespace mimic::capture
