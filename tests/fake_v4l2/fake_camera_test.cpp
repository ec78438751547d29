// The real V4l2Source (and `mimic live`) streaming from the fake_v4l2 LD_PRELOAD camera: MJPEG
// and YUYV frames end to end with the recording's pixels, format errors, EAGAIN spikes,
// irregular and corrupt frames, a camera that vanishes mid-stream and comes back, one that is
// plugged in late, interrupt() during a stream. CTest sets LD_PRELOAD (tests/CMakeLists.txt);
// each test configures the fake device through its MIMIC_FAKE_V4L2_* variables before opening.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <thread>

#include "app/run_binary.h"
#include "capture/v4l2_source.h"
#include "core/clock.h"
#include "fake_v4l2/fake_v4l2_api.h"

namespace mimic::capture {
namespace {

const char* kDevice = "/dev/video-mimic-fake";
const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
const char* kVars[] = {"FORMATS",
                       "SIZE",
                       "FPS",
                       "MAX_FRAMES",
                       "LOOP",
                       "NO_DHT",
                       "STRIDE_PAD",
                       "EAGAIN_EVERY",
                       "EAGAIN_BURST",
                       "JITTER_MS",
                       "SLOW_EVERY",
                       "SLOW_MS",
                       "ERROR_EVERY",
                       "DISCONNECT_AFTER",
                       "DISCONNECTS",
                       "GONE_MS",
                       "DISCONNECT_MODE",
                       "ABSENT_MS",
                       "LOG"};

void setVar(const std::string& name, const std::string& value) {
  ::setenv(("MIMIC_FAKE_V4L2_" + name).c_str(), value.c_str(), 1);
}

// The recording as the test decodes it itself: what the camera's frames must look like.
const std::vector<cv::Mat>& recording() {
  static const std::vector<cv::Mat> frames = [] {
    std::vector<cv::Mat> out;
    cv::VideoCapture capture(kVideo);
    cv::Mat frame;
    while (capture.read(frame)) out.push_back(frame.clone());
    return out;
  }();
  return frames;
}

double meanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  const cv::Scalar d = cv::mean(cv::abs(a - b) + cv::abs(b - a));  // saturating: |a - b|
  return (d[0] + d[1] + d[2]) / 3;
}

class FakeCamera : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded =
        reinterpret_cast<MimicFakeV4l2LoadedFn>(::dlsym(RTLD_DEFAULT, "mimic_fake_v4l2_loaded"));
    reset_ = reinterpret_cast<MimicFakeV4l2ResetFn>(::dlsym(RTLD_DEFAULT, "mimic_fake_v4l2_reset"));
    stats_ = reinterpret_cast<MimicFakeV4l2StatsFn>(::dlsym(RTLD_DEFAULT, "mimic_fake_v4l2_stats"));
    ASSERT_TRUE(loaded && reset_ && stats_)
        << "the fake camera is not preloaded: run through ctest, or with LD_PRELOAD="
        << MIMIC_FAKE_V4L2_LIB;
    for (const char* v : kVars) ::unsetenv((std::string("MIMIC_FAKE_V4L2_") + v).c_str());
    ::setenv("MIMIC_FAKE_V4L2_DEVICE", kDevice, 1);
    ::setenv("MIMIC_FAKE_V4L2_VIDEO", kVideo.c_str(), 1);
    reset_();
    ASSERT_EQ(recording().size(), 72u) << kVideo;
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(log_);
    previousLogger_ = spdlog::default_logger();
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("test", sink));
  }
  void TearDown() override {
    if (previousLogger_) spdlog::set_default_logger(previousLogger_);
  }

  MimicFakeV4l2Stats stats() const {
    MimicFakeV4l2Stats s{};
    stats_(&s);
    return s;
  }
  core::CameraConfig camera(const std::string& format = "auto") const {
    core::CameraConfig config;
    config.device = kDevice;
    config.format = format;
    return config;  // 640x480 30 fps requested; the fake camera offers the recording's 640x360
  }
  // Reads `count` frames, failing the test on an error or end of stream.
  std::vector<Frame> read(V4l2Source& source, int count) {
    std::vector<Frame> frames;
    while (int(frames.size()) < count) {
      auto frame = source.next();
      if (!frame) {
        ADD_FAILURE() << frame.error().message;
        break;
      }
      if (!*frame) {
        ADD_FAILURE() << "end of stream after " << frames.size() << " frames";
        break;
      }
      frames.push_back(std::move(**frame));
    }
    return frames;
  }
  // Every frame 640x360 and within `tolerance` (mean abs difference, levels) of the recording
  // frame its sequence number names (the camera's sequence restarts at 0 with each session,
  // Frame::seq goes on: `sessionStartSeq` is the Frame::seq of the session's first frame);
  // sequence numbers and timestamps strictly increasing.
  void expectRecordingFrames(const std::vector<Frame>& frames, double tolerance,
                             int64_t sessionStartSeq = 0) {
    for (size_t i = 0; i < frames.size(); ++i) {
      const Frame& f = frames[i];
      ASSERT_EQ(f.bgr.cols, 640);
      ASSERT_EQ(f.bgr.rows, 360);
      ASSERT_EQ(f.bgr.type(), CV_8UC3);
      const int64_t index = (f.seq - sessionStartSeq) % 72;
      const double diff = meanAbsDiff(f.bgr, recording()[index]);
      EXPECT_LT(diff, tolerance) << "frame " << f.seq;
      // ...and the content is that frame's, not any frame's: further from a distant one.
      EXPECT_LT(diff, meanAbsDiff(f.bgr, recording()[(index + 36) % 72])) << "frame " << f.seq;
      EXPECT_GT(f.timestampUs, 0);
      EXPECT_LE(f.timestampUs, f.arrivalUs) << "a driver stamp precedes the dequeue";
      if (i > 0) {
        EXPECT_GT(f.seq, frames[i - 1].seq);
        EXPECT_GT(f.timestampUs, frames[i - 1].timestampUs);
      }
    }
  }
  // Sequence numbers in [first, last] of `frames` that are missing.
  static std::vector<int64_t> missing(const std::vector<Frame>& frames) {
    std::vector<int64_t> out;
    for (size_t i = 1; i < frames.size(); ++i)
      for (int64_t s = frames[i - 1].seq + 1; s < frames[i].seq; ++s) out.push_back(s);
    return out;
  }
  // 8 buffers: a test process starved for up to ~260 ms still loses nothing to the driver.
  core::CameraConfig roomyCamera() const {
    core::CameraConfig config = camera();
    config.buffers = 8;
    return config;
  }
  // After the source is gone: nothing left open or mapped, no buffer freed while mapped.
  void expectReleased() {
    const MimicFakeV4l2Stats s = stats();
    EXPECT_EQ(s.openDevices, 0);
    EXPECT_EQ(s.liveMappings, 0);
    EXPECT_EQ(s.mappingsLeftAtClose, 0);
    EXPECT_EQ(s.busyReqbufs, 0);
    EXPECT_EQ(s.opens, s.closes);
  }

  MimicFakeV4l2ResetFn reset_ = nullptr;
  MimicFakeV4l2StatsFn stats_ = nullptr;
  std::ostringstream log_;
  std::shared_ptr<spdlog::logger> previousLogger_;
};

TEST_F(FakeCamera, StreamsMjpegFramesOfTheRecording) {
  setVar("FORMATS", "mjpeg");
  {
    auto source = V4l2Source::open(camera());
    ASSERT_TRUE(source) << source.error().message;
    EXPECT_EQ((*source)->describe(), "/dev/video-mimic-fake 640x360 MJPEG 30 fps");
    EXPECT_EQ((*source)->pixelFormat(), uint32_t(V4L2_PIX_FMT_MJPEG));
    EXPECT_EQ((*source)->nominalFps(), 30.0);
    const auto frames = read(**source, 80);  // past the end of the 72 frames: it loops
    ASSERT_EQ(frames.size(), 80u);
    expectRecordingFrames(frames, 3.0);
    EXPECT_EQ(frames.front().seq, 0);
    EXPECT_GE(frames.back().seq, 79);
    const double spanMs = (frames.back().timestampUs - frames.front().timestampUs) / 1000.0;
    EXPECT_NEAR(spanMs / double(frames.back().seq - frames.front().seq), 1000.0 / 30, 5)
        << "driver stamps ~33 ms apart";
  }
  EXPECT_NE(log_.str().find("requested 640x480, the driver chose 640x360"), std::string::npos)
      << log_.str();
  expectReleased();
}

TEST_F(FakeCamera, StreamsMjpegWithoutHuffmanTables) {
  setVar("FORMATS", "mjpeg");
  setVar("NO_DHT", "1");
  {
    auto source = V4l2Source::open(camera("mjpeg"));
    ASSERT_TRUE(source) << source.error().message;
    const auto frames = read(**source, 10);
    expectRecordingFrames(frames, 3.0);
  }
  EXPECT_EQ(log_.str().find("skipped"), std::string::npos) << log_.str();
  expectReleased();
}

TEST_F(FakeCamera, StreamsYuyvFramesOfTheRecordingWithAPaddedStride) {
  setVar("FORMATS", "yuyv");
  setVar("STRIDE_PAD", "64");
  {
    auto source = V4l2Source::open(camera());
    ASSERT_TRUE(source) << source.error().message;
    EXPECT_EQ((*source)->describe(), "/dev/video-mimic-fake 640x360 YUYV 30 fps");
    const auto frames = read(**source, 20);
    ASSERT_EQ(frames.size(), 20u);
    expectRecordingFrames(frames, 3.0);
  }
  expectReleased();
}

TEST_F(FakeCamera, AutoPrefersMjpegAndYuyvCanBeAskedFor) {
  auto mjpeg = V4l2Source::open(camera());
  ASSERT_TRUE(mjpeg) << mjpeg.error().message;
  EXPECT_EQ((*mjpeg)->pixelFormat(), uint32_t(V4L2_PIX_FMT_MJPEG));
  mjpeg->reset();
  auto yuyv = V4l2Source::open(camera("yuyv"));
  ASSERT_TRUE(yuyv) << yuyv.error().message;
  EXPECT_EQ((*yuyv)->pixelFormat(), uint32_t(V4L2_PIX_FMT_YUYV));
  expectRecordingFrames(read(**yuyv, 5), 3.0);
  yuyv->reset();
  expectReleased();
}

TEST_F(FakeCamera, TheDriversSizeAndRateAreWhatTheSourceReports) {
  setVar("SIZE", "320x240");
  setVar("FPS", "15");
  {
    auto source = V4l2Source::open(camera("yuyv"));
    ASSERT_TRUE(source) << source.error().message;
    EXPECT_EQ((*source)->describe(), "/dev/video-mimic-fake 320x240 YUYV 15 fps");
    EXPECT_EQ((*source)->width(), 320);
    EXPECT_EQ((*source)->height(), 240);
    EXPECT_EQ((*source)->nominalFps(), 15.0);
    const auto frames = read(**source, 8);
    ASSERT_EQ(frames.size(), 8u);
    for (const Frame& f : frames) {
      ASSERT_EQ(f.bgr.size(), cv::Size(320, 240));
      cv::Mat expected;
      cv::resize(recording()[f.seq % 72], expected, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
      EXPECT_LT(meanAbsDiff(f.bgr, expected), 3.0) << "frame " << f.seq;
    }
    const double meanGapMs = (frames.back().timestampUs - frames.front().timestampUs) / 1000.0 / 7;
    EXPECT_NEAR(meanGapMs, 1000.0 / 15, 8);
  }
  EXPECT_NE(log_.str().find("requested 30 fps, the driver chose 15 fps"), std::string::npos)
      << log_.str();
  expectReleased();
}

TEST_F(FakeCamera, ARecordingThatEndsStallsTheStreamUntilInterrupted) {
  setVar("MAX_FRAMES", "10");
  setVar("LOOP", "0");
  auto source = V4l2Source::open(roomyCamera());
  ASSERT_TRUE(source) << source.error().message;
  const auto frames = read(**source, 10);
  ASSERT_EQ(frames.size(), 10u);
  EXPECT_EQ(frames.back().seq - frames.front().seq, 9);
  std::thread interrupter([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(400));  // 12 frame intervals
    (*source)->interrupt();
  });
  const int64_t start = core::monotonicNowUs();
  auto frame = (*source)->next();  // no 11th frame: waits until interrupted
  const int64_t waitedUs = core::monotonicNowUs() - start;
  interrupter.join();
  ASSERT_TRUE(frame) << frame.error().message;
  EXPECT_FALSE(*frame) << "frame " << (*frame)->seq << " after the end of the recording";
  EXPECT_GE(waitedUs, 300'000);
  source->reset();
  expectReleased();
}

TEST_F(FakeCamera, UnsupportedFormatsOnlyIsAClearError) {
  setVar("FORMATS", "h264,nv12");
  auto source = V4l2Source::open(camera());
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            "/dev/video-mimic-fake: offers neither MJPEG nor YUYV (the device offers: H264 "
            "\"H.264\", NV12 \"Y/CbCr 4:2:0\")");
  expectReleased();
}

TEST_F(FakeCamera, AMissingRequestedFormatNamesWhatIsOffered) {
  setVar("FORMATS", "yuyv");
  auto source = V4l2Source::open(camera("mjpeg"));
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            "/dev/video-mimic-fake: format MJPEG not offered (the device offers: YUYV \"YUYV "
            "4:2:2\")");
  expectReleased();
}

// "Lose nothing": every gap in the sequence is a frame the driver itself dropped because the
// test held every buffer (counted by the shim; normally none), never one lost by V4l2Source.
TEST_F(FakeCamera, EagainSpikesLoseNoFrame) {
  setVar("EAGAIN_EVERY", "2");
  setVar("EAGAIN_BURST", "5");
  {
    auto source = V4l2Source::open(roomyCamera());
    ASSERT_TRUE(source) << source.error().message;
    const auto frames = read(**source, 30);
    const MimicFakeV4l2Stats s = stats();  // (frames drop once the test stops reading)
    EXPECT_GE(s.eagains, 30) << "DQBUF must have said EAGAIN on the spurious wake-ups";
    ASSERT_EQ(frames.size(), 30u);
    expectRecordingFrames(frames, 3.0);
    EXPECT_LE(int64_t(missing(frames).size()), s.framesDropped);
  }
  expectReleased();
}

TEST_F(FakeCamera, IrregularAndSlowFramesKeepTheStream) {
  setVar("JITTER_MS", "25");  // intervals 8..58 ms
  setVar("SLOW_EVERY", "7");
  setVar("SLOW_MS", "600");
  {
    auto source = V4l2Source::open(roomyCamera());
    ASSERT_TRUE(source) << source.error().message;
    const auto frames = read(**source, 24);
    const MimicFakeV4l2Stats s = stats();
    ASSERT_EQ(frames.size(), 24u);
    expectRecordingFrames(frames, 3.0);
    EXPECT_LE(int64_t(missing(frames).size()), s.framesDropped);
    int64_t longestGapUs = 0, shortestGapUs = INT64_MAX;
    for (size_t i = 1; i < frames.size(); ++i) {
      const int64_t gap = frames[i].timestampUs - frames[i - 1].timestampUs;
      longestGapUs = std::max(longestGapUs, gap);
      shortestGapUs = std::min(shortestGapUs, gap);
    }
    EXPECT_GE(longestGapUs, 550'000) << "the slow frames came late";
    EXPECT_LT(shortestGapUs, 30'000) << "the jitter made some intervals short";
  }
  expectReleased();
}

TEST_F(FakeCamera, AStallLongerThanTheWarningIsReportedAndTheStreamGoesOn) {
  setVar("SLOW_EVERY", "3");
  setVar("SLOW_MS", "5300");  // the 3rd frame comes 5.3 s late
  {
    auto source = V4l2Source::open(roomyCamera());
    ASSERT_TRUE(source) << source.error().message;
    const auto frames = read(**source, 4);
    ASSERT_EQ(frames.size(), 4u);
    expectRecordingFrames(frames, 3.0);
    EXPECT_GE(frames[3].timestampUs - frames[2].timestampUs, 5'000'000);
  }
  EXPECT_NE(log_.str().find("/dev/video-mimic-fake: no frame for 5000 ms"), std::string::npos)
      << log_.str();
  EXPECT_EQ(log_.str().find("camera lost"), std::string::npos) << "a stall is not a loss";
  expectReleased();
}

TEST_F(FakeCamera, CorruptBuffersAreSkippedAndReported) {
  setVar("ERROR_EVERY", "4");  // sequence 3, 7, 11, ... flagged
  {
    auto source = V4l2Source::open(roomyCamera());
    ASSERT_TRUE(source) << source.error().message;
    const auto frames = read(**source, 15);
    const MimicFakeV4l2Stats s = stats();
    ASSERT_EQ(frames.size(), 15u);
    expectRecordingFrames(frames, 3.0);
    EXPECT_GE(frames.back().seq, 18);
    int64_t flagged = 0, other = 0;
    for (const int64_t seq : missing(frames)) ++((seq + 1) % 4 == 0 ? flagged : other);
    for (const Frame& f : frames) EXPECT_NE((f.seq + 1) % 4, 0) << "flagged frame " << f.seq;
    EXPECT_EQ(flagged, (frames.back().seq + 1) / 4) << "every flagged frame skipped";
    EXPECT_LE(other, s.framesDropped);
  }
  EXPECT_NE(log_.str().find("/dev/video-mimic-fake: skipped a frame (the driver flagged the "
                            "buffer as corrupt); 1 skipped so far"),
            std::string::npos)
      << log_.str();
  expectReleased();
}

// The camera vanishes after 20 frames for 1.5 s; with the default 1 s reconnect interval the
// first reopen fails (ENOENT) and a later one succeeds.
class FakeCameraReconnect
    : public FakeCamera,
      public ::testing::WithParamInterface<std::pair<std::string, std::string>> {};

TEST_P(FakeCameraReconnect, VanishingCameraIsReportedAndStreamsAgainWithin2sOfItsReturn) {
  const auto& [mode, reason] = GetParam();
  setVar("DISCONNECT_AFTER", "20");
  setVar("GONE_MS", "1500");
  setVar("DISCONNECT_MODE", mode);
  {
    core::CameraConfig config = camera();
    ASSERT_EQ(config.reconnectIntervalMs, 1000);
    auto source = V4l2Source::open(config);
    ASSERT_TRUE(source) << source.error().message;
    const auto before = read(**source, 20);
    ASSERT_EQ(before.size(), 20u);
    const auto after = read(**source, 15);  // blocks through the loss and the reconnect
    ASSERT_EQ(after.size(), 15u);
    expectRecordingFrames(before, 3.0);
    const MimicFakeV4l2Stats s = stats();
    EXPECT_EQ(s.disconnects, 1);
    EXPECT_GE(s.opensWhileGone, 1) << "a reopen was tried while the camera was away";
    EXPECT_EQ(s.opens, 2);
    ASSERT_GT(s.backAtUs, 0);
    EXPECT_GT(after.front().arrivalUs, s.backAtUs);
    EXPECT_LT(after.front().arrivalUs - s.backAtUs, 2'000'000) << "streams again within 2 s";
    std::printf("camera away %.0f ms; first frame %.0f ms after it came back\n",
                (s.backAtUs - s.goneAtUs) / 1000.0,
                (after.front().arrivalUs - s.backAtUs) / 1000.0);
    EXPECT_GT(after.front().seq, before.back().seq) << "sequence keeps increasing";
    EXPECT_GT(after.front().timestampUs, before.back().timestampUs + 1'500'000);
    expectRecordingFrames(after, 3.0, after.front().seq);
    EXPECT_EQ((*source)->describe(), "/dev/video-mimic-fake 640x360 MJPEG 30 fps");
  }
  const std::string log = log_.str();
  EXPECT_NE(
      log.find("/dev/video-mimic-fake: camera lost (" + reason + "); reopening every 1000 ms"),
      std::string::npos)
      << log;
  EXPECT_NE(log.find("/dev/video-mimic-fake: camera back: /dev/video-mimic-fake 640x360 MJPEG"),
            std::string::npos)
      << log;
  expectReleased();
}

INSTANTIATE_TEST_SUITE_P(
    Modes, FakeCameraReconnect,
    ::testing::Values(std::pair<std::string, std::string>{"hup",
                                                          "poll reported an error on the device"},
                      std::pair<std::string, std::string>{"dqbuf", "VIDIOC_DQBUF: No such device"}),
    [](const auto& info) { return info.param.first; });

TEST_F(FakeCamera, ReconnectsEachTimeTheCameraVanishes) {
  setVar("DISCONNECT_AFTER", "10");
  setVar("DISCONNECTS", "2");
  setVar("GONE_MS", "300");
  {
    core::CameraConfig config = camera();
    config.reconnectIntervalMs = 200;
    auto source = V4l2Source::open(config);
    ASSERT_TRUE(source) << source.error().message;
    std::vector<Frame> all;
    for (int session = 0; session < 3; ++session) {
      const auto frames = read(**source, 10);
      ASSERT_EQ(frames.size(), 10u);
      expectRecordingFrames(frames, 3.0, frames.front().seq);
      if (!all.empty()) EXPECT_GT(frames.front().seq, all.back().seq);
      all.insert(all.end(), frames.begin(), frames.end());
    }
    const MimicFakeV4l2Stats s = stats();
    EXPECT_EQ(s.disconnects, 2);
    EXPECT_EQ(s.opens, 3);
    EXPECT_EQ(s.openDevices, 1);
  }
  expectReleased();
}

TEST_F(FakeCamera, CameraPluggedInLaterIsWaitedFor) {
  setVar("ABSENT_MS", "1200");
  {
    auto failFast = V4l2Source::open(camera());
    ASSERT_FALSE(failFast);
    EXPECT_EQ(failFast.error().message,
              "/dev/video-mimic-fake: cannot open camera: No such file or directory");
    auto source = V4l2Source::open(camera(), V4l2Source::OpenMode::kWaitForDevice);
    ASSERT_TRUE(source) << source.error().message;
    EXPECT_EQ((*source)->describe(), "/dev/video-mimic-fake (waiting for the camera)");
    const auto frames = read(**source, 5);
    ASSERT_EQ(frames.size(), 5u);
    expectRecordingFrames(frames, 3.0);
    const MimicFakeV4l2Stats s = stats();
    EXPECT_EQ(s.opens, 1);
    EXPECT_GE(s.opensWhileGone, 2);
  }
  expectReleased();
}

TEST_F(FakeCamera, InterruptEndsAWaitForTheNextFrame) {
  setVar("FPS", "1");  // next() waits up to a second for each frame
  auto source = V4l2Source::open(camera());
  ASSERT_TRUE(source) << source.error().message;
  ASSERT_EQ(read(**source, 1).size(), 1u);
  std::thread interrupter([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    (*source)->interrupt();
  });
  const int64_t start = core::monotonicNowUs();
  auto frame = (*source)->next();
  const int64_t waitedUs = core::monotonicNowUs() - start;
  interrupter.join();
  ASSERT_TRUE(frame) << frame.error().message;
  EXPECT_FALSE(*frame);
  EXPECT_LT(waitedUs, 800'000);
  source->reset();
  expectReleased();
}

// `mimic live` through the fake camera, as a user runs it.
class FakeCameraLive : public FakeCamera {
 protected:
  struct Trace {
    int lines = 0, ok = 0;
  };
  static Trace readTrace(const std::string& path) {
    Trace t;
    std::istringstream in(testing::readFile(path));
    for (std::string line; std::getline(in, line);) {
      ++t.lines;
      if (line.find("\"status\":\"ok\"") != std::string::npos) ++t.ok;
    }
    return t;
  }
};

TEST_F(FakeCameraLive, LiveRunsEndToEnd) {
  const std::string dir = testing::processTmp();
  const testing::RunResult r =
      testing::runMimic(std::string("live --device ") + kDevice + " --headless --out " + dir +
                            "/live.mp4 " + "--max-frames 40 --trace " + dir + "/live.jsonl",
                        "live");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("live: 40 frames processed"), std::string::npos) << r.err;
  const Trace t = readTrace(dir + "/live.jsonl");
  EXPECT_EQ(t.lines, 40);
  EXPECT_GE(t.ok, 36) << "a face is tracked on most frames";
  cv::VideoCapture video(dir + "/live.mp4");
  ASSERT_TRUE(video.isOpened());
  int written = 0;
  for (cv::Mat frame; video.read(frame);) ++written;
  EXPECT_EQ(written, 40);
}

TEST_F(FakeCameraLive, LiveSurvivesTheCameraVanishing) {
  setVar("DISCONNECT_AFTER", "15");
  setVar("GONE_MS", "800");
  const std::string dir = testing::processTmp();
  const testing::RunResult r = testing::runMimic(
      std::string("live --device ") + kDevice +
          " --format yuyv --headless --max-frames 40 --trace " + dir + "/vanish.jsonl",
      "vanish");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string log = r.out + r.err;  // spdlog writes to stdout
  EXPECT_NE(log.find("/dev/video-mimic-fake: camera lost"), std::string::npos) << log;
  EXPECT_NE(log.find("/dev/video-mimic-fake: camera back: /dev/video-mimic-fake 640x360 YUYV"),
            std::string::npos)
      << log;
  const Trace t = readTrace(dir + "/vanish.jsonl");
  EXPECT_EQ(t.lines, 40);
  EXPECT_GE(t.ok, 30);
}

TEST_F(FakeCameraLive, LiveOnAnUnsupportedCameraSaysWhy) {
  setVar("FORMATS", "h264");
  const testing::RunResult r =
      testing::runMimic(std::string("live --device ") + kDevice + " --headless", "h264");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("/dev/video-mimic-fake: offers neither MJPEG nor YUYV (the device "
                       "offers: H264 \"H.264\")"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace mimic::capture
