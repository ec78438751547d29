// The fixture of the fake-camera tests: it checks that the fake_v4l2 shim is preloaded, resets
// it and its MIMIC_FAKE_V4L2_* variables (the device plays single_face_smile.mp4), captures the
// log, and reads frames and the shim's counters. Also the recording as the tests decode it.
#pragma once

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "capture/v4l2_source.h"
#include "fake_v4l2/fake_v4l2_api.h"

namespace mimic::capture::fakecam {

inline const char* kDevice = "/dev/video-mimic-fake";
inline const std::string kVideo =
    std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
inline const char* kVars[] = {"FORMATS",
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

inline void setVar(const std::string& name, const std::string& value) {
  ::setenv(("MIMIC_FAKE_V4L2_" + name).c_str(), value.c_str(), 1);
}

// The recording as the test decodes it itself: what the camera's frames must look like.
inline const std::vector<cv::Mat>& recording() {
  static const std::vector<cv::Mat> frames = [] {
    std::vector<cv::Mat> out;
    cv::VideoCapture capture(kVideo);
    cv::Mat frame;
    while (capture.read(frame)) out.push_back(frame.clone());
    return out;
  }();
  return frames;
}

inline double meanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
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

}  // namespace mimic::capture::fakecam
