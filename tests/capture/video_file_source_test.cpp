// VideoFileSource on the shared recordings, damaged copies of them and image sequences.
#include "capture/video_file_source.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "core/clock.h"

namespace mimic::capture {
namespace {

namespace fs = std::filesystem;
const std::string kRecordings = std::string(MIMIC_SHARED_DIR) + "/recordings/";

fs::path scratchDir(const std::string& name) {
  fs::path dir = fs::path(MIMIC_TEST_TMP) / "capture" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Writes the first `fraction` of `source`'s bytes (optionally scrambling a middle slice).
std::string damagedCopy(const std::string& file, const std::string& name, double keep,
                        double scrambleAt = -1) {
  std::ifstream in(kRecordings + file, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  EXPECT_FALSE(bytes.empty()) << file;
  if (scrambleAt >= 0) {
    const size_t from = size_t(double(bytes.size()) * scrambleAt);
    for (size_t i = from; i < from + bytes.size() / 20; ++i) bytes[i] = char((i * 7919) % 251);
  }
  bytes.resize(size_t(double(bytes.size()) * keep));
  const std::string path = (scratchDir("damaged") / name).string();
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  return path;
}

struct Drained {
  std::vector<Frame> frames;  // pixels kept for the first frame only, to bound memory
  std::vector<cv::Size> sizes;
  std::optional<std::string> error;
};

Drained drain(FrameSource& source) {
  Drained result;
  for (;;) {
    auto next = source.next();
    if (!next) {
      result.error = next.error().message;
      break;
    }
    if (!*next) break;
    Frame frame = std::move(**next);
    result.sizes.push_back(frame.bgr.size());
    if (!result.frames.empty()) frame.bgr.release();
    result.frames.push_back(std::move(frame));
  }
  // After the end or an error, nothing more.
  auto after = source.next();
  EXPECT_TRUE(after && !*after);
  return result;
}

struct Recording {
  std::string file;
  int64_t frames;
  int width, height;
  double fps;
};

class SharedRecording : public testing::TestWithParam<Recording> {};

TEST_P(SharedRecording, DeliversEveryFrameWithMonotonicTimestamps) {
  const Recording& rec = GetParam();
  auto source = VideoFileSource::open(kRecordings + rec.file, Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_EQ((*source)->expectedFrameCount(), rec.frames);
  EXPECT_NEAR((*source)->nominalFps(), rec.fps, 0.01);
  Drained d = drain(**source);
  EXPECT_FALSE(d.error) << *d.error;
  ASSERT_EQ(int64_t(d.frames.size()), rec.frames);
  EXPECT_EQ(d.frames.front().bgr.size(), cv::Size(rec.width, rec.height));
  for (const cv::Size& size : d.sizes) ASSERT_EQ(size, cv::Size(rec.width, rec.height));
  EXPECT_EQ(d.frames.front().timestampUs, 0);
  const double periodUs = 1e6 / rec.fps;
  for (size_t i = 1; i < d.frames.size(); ++i) {
    EXPECT_EQ(d.frames[i].seq, int64_t(i));
    const double delta = double(d.frames[i].timestampUs - d.frames[i - 1].timestampUs);
    EXPECT_GT(delta, 0.5 * periodUs) << "frame " << i;
    EXPECT_LT(delta, 1.5 * periodUs) << "frame " << i;
  }
  // The last timestamp is (frames - 1) periods in: no drift from the fallback either.
  EXPECT_NEAR(double(d.frames.back().timestampUs), double(rec.frames - 1) * periodUs, periodUs / 2);
}

INSTANTIATE_TEST_SUITE_P(
    Recordings, SharedRecording,
    testing::Values(Recording{"single_face_smile.mp4", 72, 640, 360, 30.0},
                    Recording{"franck.webm", 4998, 360, 288, 25.0},
                    Recording{"pexels_langer_sad_to_joy.mp4", 472, 640, 360, 24000.0 / 1001.0},
                    Recording{"lp_d18_mouth_laugh.mp4", 216, 480, 480, 30.0}),
    [](const auto& info) { return fs::path(info.param.file).stem().string(); });

TEST(VideoFileSource, MissingFile) {
  auto source = VideoFileSource::open("/nonexistent/clip.mp4", Pacing::kFast);
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message, "/nonexistent/clip.mp4: no such file");
}

TEST(VideoFileSource, NotAVideo) {
  const std::string path = kRecordings + "README.md";
  auto source = VideoFileSource::open(path, Pacing::kFast);
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            path + ": cannot open as video (FFmpeg found no decodable video stream)");
}

TEST(VideoFileSource, TruncatedMp4WithIndexAtTheEndCannotBeOpened) {
  // single_face_smile.mp4 is ftyp, free, mdat, moov: cutting it loses the whole index.
  const std::string path = damagedCopy("single_face_smile.mp4", "smile_60.mp4", 0.6);
  auto source = VideoFileSource::open(path, Pacing::kFast);
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            path +
                ": cannot open as video (MP4 without a moov index: the file is truncated or was "
                "never finalised)");
}

TEST(VideoFileSource, TruncatedMp4WithIndexAtTheStartReportsTheMissingFrames) {
  // pexels_langer_sad_to_joy.mp4 is ftyp, moov, mdat: the index survives and promises 472.
  const std::string path = damagedCopy("pexels_langer_sad_to_joy.mp4", "pexels_60.mp4", 0.6);
  auto source = VideoFileSource::open(path, Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_EQ((*source)->expectedFrameCount(), 472);
  Drained d = drain(**source);
  const auto n = int64_t(d.frames.size());
  EXPECT_GT(n, 250);  // 60% of the bytes: FFmpeg 5.1 decodes 288 of 472
  EXPECT_LT(n, 330);
  ASSERT_TRUE(d.error);
  EXPECT_EQ(*d.error, path + ": truncated: stream ended at frame " + std::to_string(n) + " of 472");
}

TEST(VideoFileSource, TruncatedWebmReportsTheMissingFrames) {
  // WebM stores no frame count; the Duration element (199.92 s) x 25 fps gives 4998.
  const std::string path = damagedCopy("franck.webm", "franck_60.webm", 0.6);
  auto source = VideoFileSource::open(path, Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_EQ((*source)->expectedFrameCount(), 4998);
  Drained d = drain(**source);
  const auto n = int64_t(d.frames.size());
  EXPECT_GT(n, 2700);  // FFmpeg 5.1 decodes 3027
  EXPECT_LT(n, 3300);
  ASSERT_TRUE(d.error);
  EXPECT_EQ(*d.error,
            path + ": truncated: stream ended at frame " + std::to_string(n) + " of 4998");
}

// A webcam-style WebM: every sixth frame of a 72-frame clip dropped, the others keeping their
// timestamps. The header's duration x fps says 72 frames; 60 are there, and they reach the end:
// the file is complete (issue 12), in VP8 and VP9.
TEST(VideoFileSource, VariableRateWebmWithFewerFramesThanDurationTimesFpsIsComplete) {
  for (const std::string codec : {"libvpx", "libvpx-vp9"}) {
    const std::string path = (scratchDir("vfr_" + codec) / "dropped.webm").string();
    const std::string command = "ffmpeg -nostdin -y -loglevel error -i " + kRecordings +
                                "single_face_smile.mp4 -an -vf \"select='mod(n\\,6)'\" -vsync vfr "
                                "-c:v " + codec + " -b:v 1M " + path;
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    auto source = VideoFileSource::open(path, Pacing::kFast);
    ASSERT_TRUE(source) << source.error().message;
    EXPECT_GT((*source)->expectedFrameCount(), 66) << codec << ": the header's estimate";
    Drained d = drain(**source);
    EXPECT_FALSE(d.error) << codec << ": " << d.error.value_or("");
    EXPECT_EQ(d.frames.size(), 60u) << codec;
    // The dropped frames show as gaps of two periods (33.3 ms at 30 fps) in the timestamps.
    int gaps = 0;
    for (size_t i = 1; i < d.frames.size(); ++i)
      gaps += d.frames[i].timestampUs - d.frames[i - 1].timestampUs > 50000;
    EXPECT_EQ(gaps, 11) << codec;
  }
}

TEST(VideoFileSource, DamagedMiddleIsReportedAsCorrupt) {
  // 5% of the bytes scrambled at 45%; the file is complete, frames after the next keyframe
  // decode again.
  const std::string path = damagedCopy("pexels_langer_sad_to_joy.mp4", "pexels_mid.mp4", 1.0, 0.45);
  auto source = VideoFileSource::open(path, Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  Drained d = drain(**source);
  const auto n = int64_t(d.frames.size());
  EXPECT_GT(n, 150);  // FFmpeg 5.1 stops at 213
  EXPECT_LT(n, 260);
  ASSERT_TRUE(d.error);
  EXPECT_EQ(*d.error, path + ": corrupt: decoding stopped at frame " + std::to_string(n) +
                          " of 472, but later frames are readable");
}

// Writes `count` solid-colour PNGs named img_0000.png... (from `first`) into `dir`.
void writeSequence(const fs::path& dir, int first, int count, cv::Size size = {64, 48}) {
  for (int i = first; i < first + count; ++i) {
    cv::Mat image(size, CV_8UC3, cv::Scalar(i * 10, 255 - i * 10, 7));
    char name[32];
    std::snprintf(name, sizeof name, "img_%04d.png", i);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), image));
  }
}

TEST(VideoFileSource, DirectoryOfImagesInNameOrder) {
  const fs::path dir = scratchDir("sequence_dir");
  writeSequence(dir, 0, 5);
  std::ofstream(dir / "notes.txt") << "not an image";
  auto source = VideoFileSource::open(dir.string(), Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_EQ((*source)->nominalFps(), 25.0);
  EXPECT_EQ((*source)->expectedFrameCount(), 5);
  for (int i = 0; i < 5; ++i) {
    auto frame = (*source)->next();
    ASSERT_TRUE(frame && *frame) << i;
    EXPECT_EQ((*frame)->seq, i);
    EXPECT_EQ((*frame)->timestampUs, i * 40000);
    ASSERT_EQ((*frame)->bgr.size(), cv::Size(64, 48));
    EXPECT_EQ((*frame)->bgr.at<cv::Vec3b>(10, 10),
              cv::Vec3b(uint8_t(i * 10), uint8_t(255 - i * 10), 7));
  }
  auto end = (*source)->next();
  ASSERT_TRUE(end);
  EXPECT_FALSE(*end);
}

TEST(VideoFileSource, PrintfPatternFindsTheFirstIndexAndUsesTheGivenFps) {
  const fs::path dir = scratchDir("sequence_pattern");
  writeSequence(dir, 3, 4);
  auto source = VideoFileSource::open((dir / "img_%04d.png").string(), Pacing::kFast, 10.0);
  ASSERT_TRUE(source) << source.error().message;
  Drained d = drain(**source);
  EXPECT_FALSE(d.error);
  ASSERT_EQ(d.frames.size(), 4u);
  EXPECT_EQ(d.frames[3].timestampUs, 300000);
  EXPECT_EQ(d.frames[0].bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 225, 7));
}

TEST(VideoFileSource, ImageSequenceErrors) {
  const fs::path empty = scratchDir("sequence_empty");
  auto source = VideoFileSource::open(empty.string(), Pacing::kFast);
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            empty.string() + ": no images (.png, .jpg, .jpeg, .ppm, .bmp) in the directory");

  const std::string pattern = (empty / "img_%04d.png").string();
  source = VideoFileSource::open(pattern, Pacing::kFast);
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            pattern + ": no image matches the pattern (first index tried 0 to 1000)");

  const fs::path broken = scratchDir("sequence_broken");
  writeSequence(broken, 0, 5);
  std::ofstream(broken / "img_0002.png", std::ios::trunc) << "not a png";
  source = VideoFileSource::open(broken.string(), Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  Drained d = drain(**source);
  EXPECT_EQ(d.frames.size(), 2u);
  ASSERT_TRUE(d.error);
  EXPECT_EQ(*d.error, (broken / "img_0002.png").string() + ": cannot read image (frame 2 of 5)");
}

TEST(VideoFileSource, RealtimePacingIsNeverFasterThanRecorded) {
  auto source = VideoFileSource::open(kRecordings + "single_face_smile.mp4", Pacing::kRealtime);
  ASSERT_TRUE(source) << source.error().message;
  std::vector<Frame> frames;
  for (int i = 0; i < 12; ++i) {
    auto frame = (*source)->next();
    ASSERT_TRUE(frame && *frame);
    frames.push_back(std::move(**frame));
  }
  // Lower bound only: a loaded machine may deliver late, never early. 1 ms covers the
  // microseconds between the pacing origin and frame 0's arrival stamp.
  for (size_t i = 1; i < frames.size(); ++i) {
    EXPECT_GE(frames[i].arrivalUs - frames[0].arrivalUs,
              frames[i].timestampUs - frames[0].timestampUs - 1000)
        << "frame " << i;
  }
  EXPECT_GE(frames.back().arrivalUs - frames.front().arrivalUs, 11 * 33333 - 1000);
}

TEST(VideoFileSource, InterruptWakesARealtimeWait) {
  const fs::path dir = scratchDir("sequence_slow");
  writeSequence(dir, 0, 2);
  // 0.1 fps: the second frame is due 10 s after the first.
  auto source = VideoFileSource::open(dir.string(), Pacing::kRealtime, 0.1);
  ASSERT_TRUE(source) << source.error().message;
  auto first = (*source)->next();
  ASSERT_TRUE(first && *first);
  std::thread interrupter([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    (*source)->interrupt();
  });
  const int64_t start = core::monotonicNowUs();
  auto second = (*source)->next();
  const int64_t waitedUs = core::monotonicNowUs() - start;
  interrupter.join();
  ASSERT_TRUE(second);
  EXPECT_FALSE(*second);
  EXPECT_LT(waitedUs, 5'000'000) << "interrupt() must end the 10 s wait";
  auto after = (*source)->next();
  ASSERT_TRUE(after);
  EXPECT_FALSE(*after);
}

TEST(VideoFileSource, InterruptBeforeNextEndsTheStream) {
  auto source = VideoFileSource::open(kRecordings + "single_face_smile.mp4", Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  (*source)->interrupt();
  (*source)->interrupt();  // idempotent
  auto frame = (*source)->next();
  ASSERT_TRUE(frame);
  EXPECT_FALSE(*frame);
}

TEST(VideoFileSource, DescribeNamesTheInput) {
  const std::string path = kRecordings + "single_face_smile.mp4";
  auto source = VideoFileSource::open(path, Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_EQ((*source)->describe(), path + " (video, 640x360, 30 fps, 72 frames)");
}

}  // namespace
}  // namespace mimic::capture
