// V4l2Source without a camera: the error texts, and interrupt() during the reconnect wait.
#include "capture/v4l2_source.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/clock.h"

namespace mimic::capture {
namespace {

core::CameraConfig cameraAt(const std::string& device) {
  core::CameraConfig config;
  config.device = device;
  return config;
}

TEST(V4l2Source, MissingDeviceFailsFastNamingIt) {
  const int64_t start = core::monotonicNowUs();
  auto source = V4l2Source::open(cameraAt("/dev/video99"));
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message, "/dev/video99: cannot open camera: No such file or directory");
  EXPECT_LT(core::monotonicNowUs() - start, 1'000'000) << "no retrying at open";
}

TEST(V4l2Source, NonV4l2DeviceIsRejected) {
  auto source = V4l2Source::open(cameraAt("/dev/null"));
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            "/dev/null: not a V4L2 device (VIDIOC_QUERYCAP: Inappropriate ioctl for device)");

  const std::string file = std::string(MIMIC_TEST_TMP) + "/not_a_camera";
  std::ofstream(file) << "plain file";
  source = V4l2Source::open(cameraAt(file));
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            file + ": not a V4L2 device (VIDIOC_QUERYCAP: Inappropriate ioctl for device)");
}

TEST(V4l2Source, UnknownFormatIsRejectedBeforeTouchingTheDevice) {
  core::CameraConfig config = cameraAt("/dev/video99");
  config.format = "h264";
  auto source = V4l2Source::open(config);
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message,
            "/dev/video99: unknown camera format \"h264\" (expected auto, mjpeg or yuyv)");
}

TEST(V4l2Source, InterruptEndsTheReconnectWait) {
  core::CameraConfig config = cameraAt("/dev/video99");
  config.reconnectIntervalMs = 10'000;
  auto source = V4l2Source::open(config, V4l2Source::OpenMode::kWaitForDevice);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_EQ((*source)->describe(), "/dev/video99 (waiting for the camera)");
  EXPECT_EQ((*source)->nominalFps(), 0.0);
  std::thread interrupter([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    (*source)->interrupt();
  });
  const int64_t start = core::monotonicNowUs();
  auto frame = (*source)->next();  // waits for the camera to appear
  const int64_t waitedUs = core::monotonicNowUs() - start;
  interrupter.join();
  ASSERT_TRUE(frame) << frame.error().message;
  EXPECT_FALSE(*frame);
  EXPECT_GE(waitedUs, 50'000) << "next() should have been waiting";
  EXPECT_LT(waitedUs, 5'000'000) << "interrupt() must end the 10 s wait";
  auto after = (*source)->next();
  ASSERT_TRUE(after);
  EXPECT_FALSE(*after);
}

TEST(V4l2Source, InterruptBeforeNextReturnsAtOnce) {
  core::CameraConfig config = cameraAt("/dev/video99");
  config.reconnectIntervalMs = 10'000;
  auto source = V4l2Source::open(config, V4l2Source::OpenMode::kWaitForDevice);
  ASSERT_TRUE(source) << source.error().message;
  (*source)->interrupt();
  (*source)->interrupt();  // idempotent
  const int64_t start = core::monotonicNowUs();
  auto frame = (*source)->next();
  ASSERT_TRUE(frame);
  EXPECT_FALSE(*frame);
  EXPECT_LT(core::monotonicNowUs() - start, 1'000'000);
}

}  // namespace
}  // namespace mimic::capture
