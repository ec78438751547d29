#include <filesystem>
#include <opencv2/videoio.hpp>

#include "core/atomic_file.h"
#include "render/frame_sink.h"

namespace mimic::render {
namespace {

namespace fs = std::filesystem;

class VideoFileSink final : public FrameSink {
 public:
  VideoFileSink(fs::path finalPath, fs::path partialPath, cv::VideoWriter writer, cv::Size size)
      : finalPath_(std::move(finalPath)),
        partialPath_(std::move(partialPath)),
        writer_(std::move(writer)),
        size_(size) {}

  ~VideoFileSink() override {
    if (!finished_) {
      writer_.release();
      core::discardPartialFile(partialPath_.string());
    }
  }

  core::Result<void> show(const cv::Mat& bgr) override {
    if (bgr.size() != size_ || bgr.type() != CV_8UC3)
      return core::fail(finalPath_.string() + ": frame size changed mid-video");
    writer_.write(bgr);
    ++frames_;
    return {};
  }

  core::Result<void> finish() override {
    writer_.release();
    std::error_code ec;
    const auto bytes = fs::file_size(partialPath_, ec);
    if (ec || bytes == 0) return core::fail(finalPath_.string() + ": encoder wrote nothing");
    finished_ = true;  // the helper removes the partial if it cannot commit it
    return core::commitPartialFile(partialPath_.string(), finalPath_.string());
  }

 private:
  fs::path finalPath_, partialPath_;
  cv::VideoWriter writer_;
  cv::Size size_;
  int64_t frames_ = 0;
  bool finished_ = false;
};

}  // namespace

core::Result<std::unique_ptr<FrameSink>> openVideoFileSink(const std::string& path,
                                                           const std::string& fourcc, double fps,
                                                           cv::Size size) {
  const fs::path finalPath(path);
  if (fourcc.size() != 4) return core::fail(path + ": codec must be a 4-letter FourCC, got \"" + fourcc + "\"");
  if (!finalPath.has_extension())
    return core::fail(path + ": output video needs an extension (.mp4, .avi, .mkv)");
  const fs::path dir = finalPath.has_parent_path() ? finalPath.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) return core::fail(path + ": folder " + dir.string() + " does not exist");
  const fs::path partial =
      dir / ("." + finalPath.stem().string() + ".partial" + finalPath.extension().string());
  cv::VideoWriter writer;
  const int code = cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]);
  if (!writer.open(partial.string(), cv::CAP_FFMPEG, code, fps > 0 ? fps : 25.0, size, true))
    return core::fail(path + ": cannot open video encoder (codec " + fourcc + ")");
  return std::unique_ptr<FrameSink>(new VideoFileSink(finalPath, partial, std::move(writer), size));
}

}  // namespace mimic::render
