// The real V4l2Source streaming from the fake_v4l2 LD_PRELOAD camera: MJPEG and YUYV frames
// end to end with the recording's pixels, format errors, EAGAIN spikes, irregular, slow and
// corrupt frames, a camera that vanishes mid-stream and comes back, one that is plugged in
// late, interrupt() during a stream. CTest sets LD_PRELOAD (tests/CMakeLists.txt); each test
// configures the fake device through its MIMIC_FAKE_V4L2_* variables before opening.
#include "fake_v4l2/fake_camera.h"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <chrono>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "capture/v4l2_source.h"
#include "core/clock.h"

namespace mimic::capture::fakecam {
namespace {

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

// "Lose nothing": every buffer V4l2Source dequeued went back to the driver (the shim counts the
// requeues: a buffer the source kept would starve the driver, and its frames would pass below for
// driver drops), and every gap in the sequence is a frame the driver itself dropped because no
// buffer was queued (counted by the shim: ticks after the test stopped reading).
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
    EXPECT_EQ(s.requeues, s.dqbufs) << "every dequeued buffer was queued again";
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
    EXPECT_EQ(s.requeues, s.dqbufs) << "every dequeued buffer was queued again";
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
    EXPECT_EQ(s.requeues, s.dqbufs) << "every dequeued buffer, flagged ones too, was queued again";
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

}  // namespace
}  // namespace mimic::capture::fakecam
