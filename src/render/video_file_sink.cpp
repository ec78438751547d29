#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "core/atomic_file.h"
#include "render/frame_sink.h"

namespace mimic::render {
namespace {

namespace fs = std::filesystem;

class VideoFileSink final : public FrameSink {
 public:
  VideoFileSink(fs::path finalPath, fs::path partialPath, cv::VideoWriter writer, cv::Size size,
                cv::Size encoded)
      : finalPath_(std::move(finalPath)),
        partialPath_(std::move(partialPath)),
        writer_(std::move(writer)),
        size_(size),
        encoded_(encoded) {}

  ~VideoFileSink() override {
    if (!finished_) {
      writer_.release();
      core::discardPartialFile(partialPath_.string());
    }
  }

  core::Result<void> show(const cv::Mat& bgr) override {
    if (bgr.size() != size_ || bgr.type() != CV_8UC3)
      return core::fail(finalPath_.string() + ": frame size changed mid-video");
    if (encoded_ == size_) {
      writer_.write(bgr);
    } else {
      // Reuses padded_'s buffer after the first frame.
      cv::copyMakeBorder(bgr, padded_, 0, encoded_.height - size_.height, 0,
                         encoded_.width - size_.width, cv::BORDER_REPLICATE);
      writer_.write(padded_);
    }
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
  cv::Size size_, encoded_;
  cv::Mat padded_;  // odd sizes: the image with its last column/row repeated
  int64_t frames_ = 0;
  bool finished_ = false;
};

bool isFourcc(std::string_view codec) { return codec.size() == 4; }

bool openWriter(cv::VideoWriter& writer, const fs::path& path, std::string_view fourcc, double fps,
                cv::Size size) {
  const int code = cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]);
  if (writer.open(path.string(), cv::CAP_FFMPEG, code, fps > 0 ? fps : 25.0, size, true)) return true;
  core::discardPartialFile(path.string());  // a muxer may have created it before failing
  return false;
}

}  // namespace

core::Result<std::unique_ptr<FrameSink>> openVideoFileSink(const std::string& path,
                                                           const std::string& codec, double fps,
                                                           cv::Size size, std::string_view autoFirst,
                                                           std::string_view autoFallback) {
  const fs::path finalPath(path);
  const bool automatic = codec == "auto";
  if (!automatic && !isFourcc(codec))
    return core::fail(path + ": codec must be \"auto\" or a 4-letter FourCC, got \"" + codec + "\"");
  if (automatic && (!isFourcc(autoFirst) || !isFourcc(autoFallback)))
    return core::fail(path + ": the automatic codec choice needs 4-letter FourCCs");
  if (!finalPath.has_extension())
    return core::fail(path + ": output video needs an extension (.mp4, .avi, .mkv)");
  if (size.width <= 0 || size.height <= 0) return core::fail(path + ": empty video size");
  const fs::path dir = finalPath.has_parent_path() ? finalPath.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) return core::fail(path + ": folder " + dir.string() + " does not exist");
  const fs::path partial =
      dir / ("." + finalPath.stem().string() + ".partial" + finalPath.extension().string());
  const cv::Size encoded((size.width + 1) & ~1, (size.height + 1) & ~1);
  cv::VideoWriter writer;
  if (!automatic) {
    if (!openWriter(writer, partial, codec, fps, encoded))
      return core::fail(path + ": cannot open video encoder (codec " + codec + ")");
  } else if (!openWriter(writer, partial, autoFirst, fps, encoded)) {
    if (!openWriter(writer, partial, autoFallback, fps, encoded))
      return core::fail(path + ": cannot open video encoder (codec auto: neither " +
                        std::string(autoFirst) + " nor " + std::string(autoFallback) + ")");
    spdlog::warn("{}: codec auto: no {} encoder in OpenCV's FFmpeg backend here, writing {} instead",
                 path, autoFirst, autoFallback);
  }
  return std::unique_ptr<FrameSink>(
      new VideoFileSink(finalPath, partial, std::move(writer), size, encoded));
}

}  // namespace mimic::render
