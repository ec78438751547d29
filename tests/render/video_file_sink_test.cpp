// The headless video writer (openVideoFileSink): H.264 by default, the explicit codec, the
// fallback when the first choice has no encoder, odd sizes; checked with ffprobe, which
// decodes the file independently of OpenCV.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sstream>
#include <vector>

#include "../app/run_binary.h"
#include "ffprobe.h"
#include "render/frame_sink.h"

namespace mimic::testing {
namespace {

namespace fs = std::filesystem;
const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
constexpr int kFrames = 30;

// Real camera frames (640x360): what the size comparison is about.
const std::vector<cv::Mat>& cameraFrames() {
  static const std::vector<cv::Mat> frames = [] {
    std::vector<cv::Mat> out;
    cv::VideoCapture cap(kVideo, cv::CAP_FFMPEG);
    cv::Mat f;
    while (static_cast<int>(out.size()) < kFrames && cap.read(f)) out.push_back(f.clone());
    return out;
  }();
  return frames;
}

// Writes `frames` with `codec` (and "auto"'s choices) to `path`; the error text if it fails.
std::string write(const std::string& path, const std::string& codec, const std::vector<cv::Mat>& frames,
                  std::string_view autoFirst = render::kAutoCodecFirst) {
  auto sink = render::openVideoFileSink(path, codec, 30, frames.at(0).size(), autoFirst);
  if (!sink) return sink.error().message;
  for (const cv::Mat& f : frames)
    if (auto shown = (*sink)->show(f); !shown) return shown.error().message;
  if (auto done = (*sink)->finish(); !done) return done.error().message;
  return {};
}

// Collects what spdlog's default logger prints while it lives.
class LogCapture {
 public:
  LogCapture() : previous_(spdlog::default_logger()) {
    spdlog::set_default_logger(std::make_shared<spdlog::logger>(
        "capture", std::make_shared<spdlog::sinks::ostream_sink_st>(text_)));
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::shared_ptr<spdlog::logger> previous_;
};

TEST(VideoFileSink, AutoWritesH264WithEveryFrame) {
  ASSERT_EQ(cameraFrames().size(), static_cast<size_t>(kFrames));
  const std::string path = processTmp() + "/auto.mp4";
  LogCapture log;
  ASSERT_EQ(write(path, "auto", cameraFrames()), "");
  const ProbedVideo v = probeVideo(path);
  EXPECT_EQ(v.codec, "h264") << v.raw;
  EXPECT_EQ(v.frames, kFrames) << "every frame shown is in the file (the encoder's delayed frames flushed)";
  EXPECT_EQ(v.width, 640);
  EXPECT_EQ(v.height, 360);
  EXPECT_EQ(log.text(), "") << "no fallback message when H.264 opens";
  EXPECT_FALSE(fs::exists(processTmp() + "/.auto.partial.mp4"));
}

TEST(VideoFileSink, H264IsAFractionOfTheMpeg4PartTwoSizeForTheSameFrames) {
  const std::string h264 = processTmp() + "/ratio_h264.mp4", mpeg4 = processTmp() + "/ratio_mp4v.mp4";
  ASSERT_EQ(write(h264, "auto", cameraFrames()), "");
  ASSERT_EQ(write(mpeg4, "mp4v", cameraFrames()), "");
  ASSERT_EQ(probeVideo(mpeg4).codec, "mpeg4");
  const double ratio = static_cast<double>(fs::file_size(h264)) / fs::file_size(mpeg4);
  // Measured 0.33 (45 KB vs 136 KB) on these frames: libx264 at OpenCV's settings against its mpeg4.
  EXPECT_LT(ratio, 0.6) << fs::file_size(h264) << " vs " << fs::file_size(mpeg4) << " bytes";
}

TEST(VideoFileSink, ExplicitCodecIsUsed) {
  const std::string path = processTmp() + "/explicit.mkv";
  ASSERT_EQ(write(path, "FFV1", {cameraFrames().begin(), cameraFrames().begin() + 5}), "");
  const ProbedVideo v = probeVideo(path);
  EXPECT_EQ(v.codec, "ffv1") << v.raw;
  EXPECT_EQ(v.frames, 5);
}

TEST(VideoFileSink, ExplicitCodecThatCannotOpenIsAnErrorNamingIt) {
  const std::string path = processTmp() + "/nocodec.mp4";
  LogCapture log;
  EXPECT_EQ(write(path, "zzzz", cameraFrames()), path + ": cannot open video encoder (codec zzzz)");
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(processTmp() + "/.nocodec.partial.mp4"));
  EXPECT_EQ(log.text().find("instead"), std::string::npos) << "no silent fallback: " << log.text();
  EXPECT_EQ(write(path, "h.264", cameraFrames()),
            path + ": codec must be \"auto\" or a 4-letter FourCC, got \"h.264\"");
}

TEST(VideoFileSink, AutoFallsBackToMpeg4WithOneMessageNamingBothCodecs) {
  // "zzzz" stands for an H.264 that this FFmpeg cannot encode: no encoder opens for it.
  const std::string path = processTmp() + "/fallback.mp4";
  LogCapture log;
  ASSERT_EQ(write(path, "auto", cameraFrames(), "zzzz"), "");
  const ProbedVideo v = probeVideo(path);
  EXPECT_EQ(v.codec, "mpeg4") << v.raw;
  EXPECT_EQ(v.frames, kFrames);
  const std::string text = log.text();
  EXPECT_NE(text.find(path + ": codec auto: no zzzz encoder in OpenCV's FFmpeg backend here, "
                             "writing mp4v instead"),
            std::string::npos)
      << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << "one message: " << text;
}

TEST(VideoFileSink, OddSizesArePaddedToEvenNotCropped) {
  // 321x241 with a green last column and a red last row: both must survive in the file.
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 8; ++i) {
    cv::Mat f(241, 321, CV_8UC3, cv::Scalar(90, 90, 90));
    f.col(320).setTo(cv::Scalar(0, 255, 0));
    f.row(240).setTo(cv::Scalar(0, 0, 255));
    frames.push_back(f);
  }
  const std::string path = processTmp() + "/odd.mp4";
  ASSERT_EQ(write(path, "auto", frames), "");
  const ProbedVideo v = probeVideo(path);
  EXPECT_EQ(v.codec, "h264") << v.raw;
  EXPECT_EQ(v.width, 322);
  EXPECT_EQ(v.height, 242);
  EXPECT_EQ(v.frames, 8);
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  cv::Mat decoded;
  ASSERT_TRUE(cap.read(decoded));
  ASSERT_EQ(decoded.size(), cv::Size(322, 242));
  const cv::Vec3b column = decoded.at<cv::Vec3b>(100, 320), row = decoded.at<cv::Vec3b>(240, 100);
  EXPECT_GT(column[1], 180) << "the last column, green";
  EXPECT_LT(column[2], 80);
  EXPECT_GT(row[2], 180) << "the last row, red";
  EXPECT_LT(row[1], 80);
}

}  // namespace
}  // namespace mimic::testing
