// Sessions (capture/session_writer.h, session_source.h): frames from a real recording written
// to a session and read back (count, timestamps exact, pixels within JPEG tolerance), a writer
// SIGKILLed mid-way whose session replays up to its last flushed frame, and bad sessions
// reported naming the file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "capture/session_source.h"
#include "capture/session_writer.h"
#include "capture/video_file_source.h"
#include "core/atomic_file.h"

namespace mimic::capture {
namespace {

namespace fs = std::filesystem;

const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
constexpr int kVideoFrames = 72;  // 640x360, 30 fps (the replay tests' clip)

std::string freshDir(const std::string& name) {
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/session_" + name;
  fs::remove_all(dir);
  return dir;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

SessionInfo fileInfo() {
  SessionInfo info;
  info.mimicVersion = "test";
  info.source = kVideo;
  info.width = 640;
  info.height = 360;
  info.fps = 30;
  return info;
}

// Records the first `maxFrames` frames of kVideo (arrival times as delivered); returns how many.
int64_t recordVideo(const std::string& dir, int64_t maxFrames, bool finish) {
  auto source = VideoFileSource::open(kVideo, Pacing::kFast);
  if (!source) return -1;
  auto writer = SessionWriter::create(dir, fileInfo());
  if (!writer) return -2;
  while (writer->frames() < maxFrames) {
    auto frame = (*source)->next();
    if (!frame || !frame->has_value()) break;
    if (!writer->write(**frame)) return -3;
  }
  if (finish && !writer->finish()) return -4;
  return writer->frames();
}

// Every frame of kVideo, for comparison.
std::vector<Frame> sourceFrames() {
  std::vector<Frame> frames;
  auto source = VideoFileSource::open(kVideo, Pacing::kFast);
  EXPECT_TRUE(source.has_value());
  if (!source) return frames;
  while (auto frame = (*source)->next()) {
    if (!frame->has_value()) break;
    Frame copy = **frame;
    copy.bgr = copy.bgr.clone();  // the source reuses its buffers
    frames.push_back(std::move(copy));
  }
  return frames;
}

std::string errorOpening(const std::string& dir) {
  auto s = SessionSource::open(dir, Pacing::kFast);
  return s ? std::string("(opened)") : s.error().message;
}

TEST(Session, RoundTripKeepsCountTimestampsAndPixels) {
  const std::string dir = freshDir("roundtrip");
  ASSERT_EQ(recordVideo(dir, 1000, true), kVideoFrames);
  const std::vector<Frame> expected = sourceFrames();
  ASSERT_EQ(expected.size(), static_cast<size_t>(kVideoFrames));

  auto session = SessionSource::open(dir, Pacing::kFast);
  ASSERT_TRUE(session.has_value()) << session.error().message;
  EXPECT_TRUE((*session)->recoveryNote().empty()) << (*session)->recoveryNote();
  EXPECT_TRUE((*session)->info().complete);
  EXPECT_EQ((*session)->info().frameCount, kVideoFrames);
  EXPECT_EQ((*session)->info().width, 640);
  EXPECT_DOUBLE_EQ((*session)->nominalFps(), 30);
  EXPECT_EQ((*session)->expectedFrameCount(), kVideoFrames);
  size_t n = 0;
  double worstMeanDiff = 0;
  while (auto frame = (*session)->next()) {
    ASSERT_TRUE(frame.has_value()) << frame.error().message;
    if (!frame->has_value()) break;
    ASSERT_LT(n, expected.size());
    const Frame& got = **frame;
    EXPECT_EQ(got.seq, expected[n].seq);
    EXPECT_EQ(got.timestampUs, expected[n].timestampUs) << "frame " << n;
    ASSERT_EQ(got.bgr.size(), expected[n].bgr.size());
    // JPEG at quality 95: a mean absolute difference around 1 grey level; a wrong frame (the
    // clip's neighbours differ by a few levels only where the face moves) or wrong colour
    // order gives far more.
    cv::Mat diff;
    cv::absdiff(got.bgr, expected[n].bgr, diff);
    const cv::Scalar mean = cv::mean(diff);
    worstMeanDiff = std::max(worstMeanDiff, (mean[0] + mean[1] + mean[2]) / 3);
    ++n;
  }
  EXPECT_EQ(n, expected.size());
  EXPECT_LT(worstMeanDiff, 3.0);
  EXPECT_FALSE(fs::exists(dir + "/session.json.partial"));

  // FFmpeg reads the frames as a plain MJPEG stream (ffmpeg -f mjpeg -i frames.mjpeg).
  cv::VideoCapture mjpeg(dir + "/frames.mjpeg", cv::CAP_FFMPEG);
  ASSERT_TRUE(mjpeg.isOpened());
  cv::Mat image;
  int decoded = 0;
  while (mjpeg.read(image)) ++decoded;
  EXPECT_EQ(decoded, kVideoFrames);
}

TEST(Session, RealtimePacingFollowsTheCaptureTimestamps) {
  const std::string dir = freshDir("paced");
  ASSERT_EQ(recordVideo(dir, 10, true), 10);
  auto session = SessionSource::open(dir, Pacing::kRealtime);
  ASSERT_TRUE(session.has_value()) << session.error().message;
  std::vector<int64_t> arrival, capture;
  while (auto frame = (*session)->next()) {
    if (!frame->has_value()) break;
    arrival.push_back((*frame)->arrivalUs);
    capture.push_back((*frame)->timestampUs);
  }
  ASSERT_EQ(arrival.size(), 10u);
  // Frame 9 is due 9/30 s after frame 0; generous bounds (a loaded CI machine).
  const int64_t span = capture[9] - capture[0];
  EXPECT_GE(arrival[9] - arrival[0], span - 2000);
  EXPECT_LT(arrival[9] - arrival[0], span + 250000);
}

TEST(Session, UnfinishedSessionReplaysItsCompleteFramesAndSaysSo) {
  const std::string dir = freshDir("unfinished");
  ASSERT_EQ(recordVideo(dir, 20, /*finish=*/false), 20);
  // What a kill mid-frame leaves: half an image and half a timestamps line after frame 19.
  const std::string frames = slurp(dir + "/frames.mjpeg");
  std::ofstream(dir + "/frames.mjpeg", std::ios::app | std::ios::binary) << frames.substr(0, 5000);
  std::ofstream(dir + "/timestamps.csv", std::ios::app) << "20,123";
  auto session = SessionSource::open(dir, Pacing::kFast);
  ASSERT_TRUE(session.has_value()) << session.error().message;
  EXPECT_EQ((*session)->recoveryNote(),
            dir +
                ": the recording was not finished (killed?): recovered 20 frames; ignored a "
                "torn timestamps.csv line and 5000 bytes of frames.mjpeg after the last "
                "listed frame");
  int n = 0;
  while (auto frame = (*session)->next()) {
    ASSERT_TRUE(frame.has_value()) << frame.error().message;
    if (!frame->has_value()) break;
    ++n;
  }
  EXPECT_EQ(n, 20);
}

TEST(SessionKill, KilledWriterLeavesASessionReplayableToItsLastFrame) {
  // The children run before this process touches OpenCV (its thread pools do not survive fork).
  std::mt19937 rng(5);
  std::vector<std::string> dirs;
  for (int k = 0; k < 4; ++k) {
    const std::string dir = freshDir("kill" + std::to_string(k));
    dirs.push_back(dir);
    const pid_t pid = fork();
    if (pid == 0) {
      recordVideo(dir, 1000, true);
      _exit(0);
    }
    // Wait for the first frame (slow to come under sanitizers), then kill at a random moment
    // while frames are written. (A session killed before its first frame holds none: replay
    // then says "<dir>: session holds no frames".)
    std::error_code ec;
    for (int i = 0; i < 2500 && !(fs::file_size(dir + "/frames.mjpeg", ec) > 0 && !ec); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::this_thread::sleep_for(std::chrono::microseconds(5000 + rng() % 100000));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
  }
  const std::vector<Frame> expected = sourceFrames();
  int killedMidway = 0;
  for (const std::string& dir : dirs) {
    auto session = SessionSource::open(dir, Pacing::kFast);
    ASSERT_TRUE(session.has_value()) << session.error().message;
    const int64_t count = (*session)->expectedFrameCount();
    if (!(*session)->info().complete) {
      ++killedMidway;
      EXPECT_NE((*session)->recoveryNote().find("recovered " + std::to_string(count) + " frames"),
                std::string::npos)
          << (*session)->recoveryNote();
    }
    // Every recovered frame decodes and is the source's frame at its time.
    int64_t n = 0;
    while (auto frame = (*session)->next()) {
      ASSERT_TRUE(frame.has_value()) << dir << ": " << frame.error().message;
      if (!frame->has_value()) break;
      ASSERT_LT(n, static_cast<int64_t>(expected.size()));
      EXPECT_EQ((*frame)->timestampUs, expected[static_cast<size_t>(n)].timestampUs);
      cv::Mat diff;
      cv::absdiff((*frame)->bgr, expected[static_cast<size_t>(n)].bgr, diff);
      EXPECT_LT(cv::mean(diff)[1], 3.0) << dir << " frame " << n;
      ++n;
    }
    EXPECT_EQ(n, count);
  }
  EXPECT_GE(killedMidway, 2) << "the writers finished before the kill: nothing was tested";
}

TEST(SessionErrors, BadSessionsAreReportedNamingTheFile) {
  EXPECT_EQ(errorOpening("/nonexistent/session"), "/nonexistent/session: no such folder");
  const std::string empty = freshDir("empty");
  fs::create_directories(empty);
  EXPECT_EQ(errorOpening(empty), empty + ": not a session (no session.json)");
  EXPECT_FALSE(SessionSource::isSession(empty));

  const std::string dir = freshDir("bad");
  ASSERT_EQ(recordVideo(dir, 6, true), 6);
  ASSERT_TRUE(SessionSource::isSession(dir));
  auto writeAgain = SessionWriter::create(dir, fileInfo());
  ASSERT_FALSE(writeAgain.has_value());
  EXPECT_EQ(writeAgain.error().message,
            dir + ": already holds a session (session.json): record into a new folder");

  const std::string json = slurp(dir + "/session.json");
  const std::string ts = slurp(dir + "/timestamps.csv");
  const std::string frames = slurp(dir + "/frames.mjpeg");
  auto restore = [&] {
    ASSERT_TRUE(core::writeFileAtomic(dir + "/session.json", json).has_value());
    ASSERT_TRUE(core::writeFileAtomic(dir + "/timestamps.csv", ts).has_value());
    ASSERT_TRUE(core::writeFileAtomic(dir + "/frames.mjpeg", frames).has_value());
  };
  auto lines = core::readCompleteLines(dir + "/timestamps.csv");
  ASSERT_EQ(lines->lines.size(), 7u);

  std::ofstream(dir + "/session.json") << "{not json";
  EXPECT_EQ(errorOpening(dir), dir + "/session.json: not valid JSON");
  std::ofstream(dir + "/session.json") << R"({"format":"something-else"})";
  EXPECT_EQ(errorOpening(dir),
            dir + "/session.json: not a mimic session (format is not \"mimic-session\")");
  restore();

  // Timestamps and frames disagree: one line fewer than session.json's count.
  std::string shorter = ts.substr(0, ts.size() - lines->lines.back().size() - 1);
  std::ofstream(dir + "/timestamps.csv") << shorter;
  EXPECT_EQ(errorOpening(dir), dir + "/timestamps.csv: lists 5 frames, session.json says 6");
  restore();
  // frames.mjpeg shorter than what timestamps.csv lists.
  std::ofstream(dir + "/frames.mjpeg", std::ios::binary) << frames.substr(0, frames.size() - 10);
  EXPECT_EQ(errorOpening(dir), dir + "/frames.mjpeg: holds " + std::to_string(frames.size() - 10) +
                                   " bytes, but timestamps.csv lists 6 frames ending at byte " +
                                   std::to_string(frames.size()) +
                                   " (frames and timestamps disagree)");
  restore();
  std::ofstream(dir + "/timestamps.csv", std::ios::app) << "x,y\n";
  EXPECT_EQ(errorOpening(dir), dir +
                                   "/timestamps.csv: line 8: expected "
                                   "seq,capture_us,arrival_us,offset,bytes (integers)");
  restore();

  // A corrupt frame: frame 3's JPEG start marker overwritten.
  const std::vector<std::string>& l = lines->lines;
  long long seq, cap, arr, offset, bytes;
  ASSERT_EQ(
      std::sscanf(l[4].c_str(), "%lld,%lld,%lld,%lld,%lld", &seq, &cap, &arr, &offset, &bytes), 5);
  std::string damaged = frames;
  damaged[static_cast<size_t>(offset)] = 0;
  std::ofstream(dir + "/frames.mjpeg", std::ios::binary) << damaged;
  auto session = SessionSource::open(dir, Pacing::kFast);
  ASSERT_TRUE(session.has_value()) << session.error().message;
  int good = 0;
  for (;;) {
    auto frame = (*session)->next();
    if (!frame) {
      EXPECT_EQ(frame.error().message,
                dir + "/frames.mjpeg: frame 3 (seq 3, bytes " + std::to_string(offset) + ".." +
                    std::to_string(offset + bytes) + ") is not a decodable JPEG");
      break;
    }
    ASSERT_TRUE(frame->has_value()) << "the damaged frame was not reported";
    ++good;
  }
  EXPECT_EQ(good, 3);
  auto after = (*session)->next();
  ASSERT_TRUE(after.has_value());
  EXPECT_FALSE(after->has_value()) << "after an error, the end";
  restore();
}

}  // namespace
}  // namespace mimic::capture
