// Frames from a V4L2 camera (a UVC webcam), through raw ioctls and mmap streaming.
//
// open() negotiates, maps the buffers and starts streaming, or fails fast with a message that
// names the device:
//   "/dev/video99: cannot open camera: No such file or directory"
//   "/dev/null: not a V4L2 device (VIDIOC_QUERYCAP: Inappropriate ioctl for device)"
//   "/dev/video1: not a video capture device (\"<card>\" lacks V4L2_CAP_VIDEO_CAPTURE)"
//   "/dev/video0: \"<card>\" does not support streaming I/O (lacks V4L2_CAP_STREAMING)"
//   "/dev/video0: format MJPEG not offered (the device offers: YUYV \"YUYV 4:2:2\")"
//   "/dev/video0: offers neither MJPEG nor YUYV (the device offers: H264 \"H.264\")"
//   "/dev/video0: unknown camera format \"h264\" (expected auto, mjpeg or yuyv)"
// Format: config.format "auto" takes MJPEG when offered (a USB 2 camera can send 640x480 at
// 30 fps only compressed), else YUYV. The driver may adjust resolution and frame rate; the
// values actually negotiated are what describe(), width(), height() and nominalFps() report
// (a warning is logged when they differ from the config).
//
// Frames: Frame::timestampUs is the driver's buffer timestamp when the buffer is flagged
// V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC (UVC stamps the start of exposure/transfer), else the
// time of dequeue (core::monotonicNowUs()). Frame::seq follows the driver's buffer sequence,
// so frames the driver dropped show as gaps; it starts at 0 and keeps increasing across
// reconnects. Buffers the driver flags as erroneous, and frames that fail to decode, are
// skipped with a (rate-limited) warning. Steady-state capture does not allocate: pixels are
// converted straight from the mmap buffer into recycled images (BgrPool).
//
// Disconnection: when the device disappears (ENODEV/EIO from an ioctl, POLLERR/POLLHUP) the
// source logs a warning naming the device, closes it and tries to reopen it (with the same
// config) every config.reconnectIntervalMs; next() blocks meanwhile and continues streaming
// once it is back. interrupt() ends the wait at once. OpenMode::kWaitForDevice starts in that
// state when the first open fails (camera not plugged in yet); only an invalid config.format
// is still an error from open().
//
// Thread safety: as FrameSource. next() never busy-waits: it sleeps in poll() on the device
// and on an eventfd that interrupt() signals. describe()/nominalFps() may be called from any
// thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "capture/frame_source.h"
#include "capture/pixel_convert.h"
#include "core/config.h"

struct v4l2_buffer;  // <linux/videodev2.h>, kept out of this header

namespace mimic::capture {

class V4l2Source final : public FrameSource {
 public:
  enum class OpenMode {
    kFailFast,       // any failure of the first open is an error
    kWaitForDevice,  // a failure to open starts the reconnect loop instead
  };
  // Interval without frames after which next() logs that the camera has stalled.
  static constexpr int kStallWarningMs = 5000;

  static core::Result<std::unique_ptr<V4l2Source>> open(const core::CameraConfig& config,
                                                        OpenMode mode = OpenMode::kFailFast);

  ~V4l2Source() override;
  V4l2Source(const V4l2Source&) = delete;
  V4l2Source& operator=(const V4l2Source&) = delete;

  core::Result<std::optional<Frame>> next() override;
  void interrupt() override;
  // "/dev/video0 640x480 MJPEG 30 fps", or "/dev/video0 (waiting for the camera)".
  std::string describe() const override;
  double nominalFps() const override { return fps_.load(); }

  // Negotiated values of the current (or last) session; 0 before the first.
  int width() const { return width_; }
  int height() const { return height_; }
  uint32_t pixelFormat() const { return pixelFormat_; }

 private:
  struct MappedBuffer {
    void* start = nullptr;
    size_t length = 0;
  };

  explicit V4l2Source(const core::CameraConfig& config) : config_(config) {}

  // Opens, negotiates, maps and starts streaming; on failure everything is released.
  core::Result<void> start();
  // The steps of start() after the open, in order; each leaves what it set up for stop().
  core::Result<void> startStreaming();
  // VIDIOC_QUERYCAP: a video capture device with streaming I/O.
  core::Result<void> checkCapabilities();
  // VIDIOC_ENUM_FMT: the fourcc config.format asks for among those offered.
  core::Result<uint32_t> chooseFormat();
  // VIDIOC_S_FMT at config.width x height; sets width_, height_, bytesPerLine_, pixelFormat_
  // to what the driver chose (a warning when the size differs).
  core::Result<void> setFormat(uint32_t fourcc);
  // VIDIOC_S_PARM at config.fps where the driver allows it; sets fps_ (0 when unknown). Never
  // fails: a refused rate is a warning.
  void setFrameRate();
  // VIDIOC_REQBUFS, then VIDIOC_QUERYBUF, mmap and VIDIOC_QBUF for each buffer.
  core::Result<void> mapBuffers();
  // VIDIOC_STREAMON; starts a new session (sequence numbers continue) and the description.
  core::Result<void> streamOn();
  // Stops streaming and releases buffers and the fd; idempotent.
  void stop();
  // Logs the loss, closes the device.
  void lost(const std::string& reason);
  // Reopens every reconnectIntervalMs until success (true) or interrupt() (false).
  bool reconnect();
  // Converts a dequeued buffer into `frame`; false when the frame is to be skipped.
  bool convert(const ::v4l2_buffer& buffer, Frame& frame);
  void skipFrame(const std::string& why);
  void setDescription(std::string text);

  core::CameraConfig config_;
  int fd_ = -1;
  int wakeFd_ = -1;  // eventfd: interrupt() makes it readable
  std::vector<MappedBuffer> buffers_;
  bool streaming_ = false;

  int width_ = 0;
  int height_ = 0;
  int bytesPerLine_ = 0;
  uint32_t pixelFormat_ = 0;
  std::atomic<double> fps_{0};

  bool sessionStarted_ = false;
  uint32_t sessionFirstSequence_ = 0;
  int64_t seqBase_ = 0;
  int64_t lastSeq_ = -1;
  int64_t skipped_ = 0;

  BgrPool pool_;
  std::atomic<bool> interrupted_{false};
  mutable std::mutex descriptionMutex_;
  std::string description_;
};

}  // namespace mimic::capture
