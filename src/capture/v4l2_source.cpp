#include "capture/v4l2_source.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "core/clock.h"

namespace mimic::capture {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

std::string fourccText(uint32_t fourcc) {
  if (fourcc == V4L2_PIX_FMT_MJPEG) return "MJPEG";
  std::string text;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xFF);
    if (c != ' ' && c != '\0') text += c;
  }
  return text;
}

bool isMjpeg(uint32_t fourcc) {
  return fourcc == V4L2_PIX_FMT_MJPEG || fourcc == V4L2_PIX_FMT_JPEG;
}

bool isDeviceGone(int error) { return error == ENODEV || error == EIO; }

struct OfferedFormat {
  uint32_t fourcc;
  std::string description;
};

std::string listOffered(const std::vector<OfferedFormat>& offered) {
  if (offered.empty()) return "nothing";
  std::string text;
  for (const auto& f : offered) {
    if (!text.empty()) text += ", ";
    text += fmt::format("{} \"{}\"", fourccText(f.fourcc), f.description);
  }
  return text;
}

}  // namespace

core::Result<std::unique_ptr<V4l2Source>> V4l2Source::open(const core::CameraConfig& config,
                                                           OpenMode mode) {
  if (config.format != "auto" && config.format != "mjpeg" && config.format != "yuyv") {
    return core::fail(fmt::format("{}: unknown camera format \"{}\" (expected auto, mjpeg or yuyv)",
                                  config.device, config.format));
  }
  std::unique_ptr<V4l2Source> source(new V4l2Source(config));
  source->wakeFd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (source->wakeFd_ < 0) {
    return core::fail(
        fmt::format("{}: cannot create eventfd: {}", config.device, std::strerror(errno)));
  }
  if (auto started = source->start(); !started) {
    if (mode == OpenMode::kFailFast) return std::unexpected(started.error());
    spdlog::warn("{}; waiting for the camera, retrying every {} ms", started.error().message,
                 config.reconnectIntervalMs);
    source->setDescription(config.device + " (waiting for the camera)");
  }
  return source;
}

V4l2Source::~V4l2Source() {
  stop();
  if (wakeFd_ >= 0) ::close(wakeFd_);
}

core::Result<void> V4l2Source::start() {
  const std::string& dev = config_.device;
  fd_ = ::open(dev.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0)
    return core::fail(fmt::format("{}: cannot open camera: {}", dev, std::strerror(errno)));
  if (auto streaming = startStreaming(); !streaming) {
    stop();  // releases what the steps before the failure set up
    return streaming;
  }
  return {};
}

core::Result<void> V4l2Source::startStreaming() {
  if (auto checked = checkCapabilities(); !checked) return checked;
  const core::Result<uint32_t> chosen = chooseFormat();
  if (!chosen) return std::unexpected(chosen.error());
  if (auto set = setFormat(*chosen); !set) return set;
  setFrameRate();
  if (auto mapped = mapBuffers(); !mapped) return mapped;
  return streamOn();
}

core::Result<void> V4l2Source::checkCapabilities() {
  const std::string& dev = config_.device;
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) {
    return core::fail(
        fmt::format("{}: not a V4L2 device (VIDIOC_QUERYCAP: {})", dev, std::strerror(errno)));
  }
  const uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  const std::string card(reinterpret_cast<const char*>(cap.card));
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
    return core::fail(fmt::format(
        "{}: not a video capture device (\"{}\" lacks V4L2_CAP_VIDEO_CAPTURE)", dev, card));
  }
  if (!(caps & V4L2_CAP_STREAMING)) {
    return core::fail(fmt::format(
        "{}: \"{}\" does not support streaming I/O (lacks V4L2_CAP_STREAMING)", dev, card));
  }
  return {};
}

core::Result<uint32_t> V4l2Source::chooseFormat() {
  const std::string& dev = config_.device;
  std::vector<OfferedFormat> offered;
  for (uint32_t index = 0;; ++index) {
    v4l2_fmtdesc desc{};
    desc.index = index;
    desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_ENUM_FMT, &desc) < 0) break;
    offered.push_back({desc.pixelformat, reinterpret_cast<const char*>(desc.description)});
  }
  auto find = [&](auto predicate) -> uint32_t {
    for (const auto& f : offered) {
      if (predicate(f.fourcc)) return f.fourcc;
    }
    return 0;
  };
  const uint32_t mjpeg = find(isMjpeg);
  const uint32_t yuyv = find([](uint32_t f) { return f == V4L2_PIX_FMT_YUYV; });
  uint32_t chosen = 0;
  if (config_.format == "mjpeg") {
    chosen = mjpeg;
    if (!chosen) {
      return core::fail(fmt::format("{}: format MJPEG not offered (the device offers: {})", dev,
                                    listOffered(offered)));
    }
  } else if (config_.format == "yuyv") {
    chosen = yuyv;
    if (!chosen) {
      return core::fail(fmt::format("{}: format YUYV not offered (the device offers: {})", dev,
                                    listOffered(offered)));
    }
  } else {
    chosen = mjpeg ? mjpeg : yuyv;
    if (!chosen) {
      return core::fail(fmt::format("{}: offers neither MJPEG nor YUYV (the device offers: {})",
                                    dev, listOffered(offered)));
    }
  }
  return chosen;
}

core::Result<void> V4l2Source::setFormat(uint32_t chosen) {
  const std::string& dev = config_.device;
  v4l2_format format{};
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  format.fmt.pix.width = static_cast<uint32_t>(config_.width);
  format.fmt.pix.height = static_cast<uint32_t>(config_.height);
  format.fmt.pix.pixelformat = chosen;
  format.fmt.pix.field = V4L2_FIELD_ANY;
  if (xioctl(fd_, VIDIOC_S_FMT, &format) < 0) {
    return core::fail(fmt::format("{}: cannot set {} {}x{} (VIDIOC_S_FMT: {})", dev,
                                  fourccText(chosen), config_.width, config_.height,
                                  std::strerror(errno)));
  }
  if (format.fmt.pix.pixelformat != chosen) {
    return core::fail(fmt::format("{}: driver replaced {} by {}", dev, fourccText(chosen),
                                  fourccText(format.fmt.pix.pixelformat)));
  }
  width_ = static_cast<int>(format.fmt.pix.width);
  height_ = static_cast<int>(format.fmt.pix.height);
  bytesPerLine_ = static_cast<int>(format.fmt.pix.bytesperline);
  if (bytesPerLine_ == 0) bytesPerLine_ = 2 * width_;
  pixelFormat_ = chosen;
  if (width_ != config_.width || height_ != config_.height) {
    spdlog::warn("{}: requested {}x{}, the driver chose {}x{}", dev, config_.width, config_.height,
                 width_, height_);
  }
  return {};
}

void V4l2Source::setFrameRate() {
  const std::string& dev = config_.device;
  double fps = 0;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 &&
      (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    parm.parm.capture.timeperframe = {1, static_cast<uint32_t>(config_.fps)};
    if (xioctl(fd_, VIDIOC_S_PARM, &parm) < 0) {
      spdlog::warn("{}: cannot set {} fps (VIDIOC_S_PARM: {})", dev, config_.fps,
                   std::strerror(errno));
      xioctl(fd_, VIDIOC_G_PARM, &parm);
    }
    const auto& tpf = parm.parm.capture.timeperframe;
    if (tpf.numerator > 0) fps = double(tpf.denominator) / double(tpf.numerator);
  }
  fps_ = fps;
  if (fps > 0 && std::abs(fps - config_.fps) > 0.1) {
    spdlog::warn("{}: requested {} fps, the driver chose {:g} fps", dev, config_.fps, fps);
  }
}

core::Result<void> V4l2Source::mapBuffers() {
  const std::string& dev = config_.device;
  v4l2_requestbuffers request{};
  request.count = static_cast<uint32_t>(config_.buffers);
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &request) < 0) {
    return core::fail(fmt::format("{}: cannot allocate {} streaming buffers (VIDIOC_REQBUFS: {})",
                                  dev, config_.buffers, std::strerror(errno)));
  }
  if (request.count < 2) {
    return core::fail(fmt::format("{}: only {} streaming buffer(s) granted, need at least 2", dev,
                                  request.count));
  }
  for (uint32_t i = 0; i < request.count; ++i) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &buffer) < 0) {
      return core::fail(fmt::format("{}: VIDIOC_QUERYBUF {}: {}", dev, i, std::strerror(errno)));
    }
    void* start =
        ::mmap(nullptr, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buffer.m.offset);
    if (start == MAP_FAILED) {
      return core::fail(fmt::format("{}: cannot map buffer {}: {}", dev, i, std::strerror(errno)));
    }
    buffers_.push_back({start, buffer.length});
    if (xioctl(fd_, VIDIOC_QBUF, &buffer) < 0) {
      return core::fail(fmt::format("{}: VIDIOC_QBUF {}: {}", dev, i, std::strerror(errno)));
    }
  }
  return {};
}

core::Result<void> V4l2Source::streamOn() {
  const std::string& dev = config_.device;
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) < 0) {
    return core::fail(
        fmt::format("{}: cannot start streaming (VIDIOC_STREAMON: {})", dev, std::strerror(errno)));
  }
  streaming_ = true;
  sessionStarted_ = false;
  seqBase_ = lastSeq_ + 1;
  const double fps = fps_.load();
  setDescription(fmt::format("{} {}x{} {} {}", dev, width_, height_, fourccText(pixelFormat_),
                             fps > 0 ? fmt::format("{:g} fps", fps) : std::string("? fps")));
  return {};
}

void V4l2Source::stop() {
  if (fd_ >= 0 && streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);  // fails harmlessly on a vanished device
  }
  streaming_ = false;
  for (const auto& b : buffers_) ::munmap(b.start, b.length);
  buffers_.clear();
  if (fd_ >= 0) {
    // Releasing the buffers lets the next session pick another format or buffer count.
    v4l2_requestbuffers request{};
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    xioctl(fd_, VIDIOC_REQBUFS, &request);
    ::close(fd_);
    fd_ = -1;
  }
}

void V4l2Source::lost(const std::string& reason) {
  spdlog::warn("{}: camera lost ({}); reopening every {} ms", config_.device, reason,
               config_.reconnectIntervalMs);
  stop();
  setDescription(config_.device + " (waiting for the camera)");
}

bool V4l2Source::reconnect() {
  std::string lastError;
  while (!interrupted_.load()) {
    pollfd wake{wakeFd_, POLLIN, 0};
    const int r = ::poll(&wake, 1, config_.reconnectIntervalMs);
    if (r < 0 && errno != EINTR) {
      spdlog::warn("{}: poll failed while waiting for the camera: {}", config_.device,
                   std::strerror(errno));
    }
    if (interrupted_.load() || (r > 0 && (wake.revents & POLLIN))) return false;
    auto started = start();
    if (started) {
      spdlog::info("{}: camera back: {}", config_.device, describe());
      return true;
    }
    if (started.error().message != lastError) {
      lastError = started.error().message;
      spdlog::debug("{}; still waiting", lastError);
    }
  }
  return false;
}

void V4l2Source::skipFrame(const std::string& why) {
  ++skipped_;
  if (skipped_ == 1 || skipped_ % 100 == 0) {
    spdlog::warn("{}: skipped a frame ({}); {} skipped so far", config_.device, why, skipped_);
  }
}

bool V4l2Source::convert(const ::v4l2_buffer& buffer, Frame& frame) {
  if (buffer.flags & V4L2_BUF_FLAG_ERROR) {
    skipFrame("the driver flagged the buffer as corrupt");
    return false;
  }
  if (buffer.index >= buffers_.size()) {
    skipFrame(fmt::format("unknown buffer index {}", buffer.index));
    return false;
  }
  const auto* data = static_cast<const uint8_t*>(buffers_[buffer.index].start);
  const size_t bytes = std::min<size_t>(buffer.bytesused, buffers_[buffer.index].length);
  BgrPool::Slot& slot = pool_.acquire();
  const core::Result<void> converted =
      isMjpeg(pixelFormat_) ? mjpegToBgr(data, bytes, slot.image)
                            : yuyvToBgr(data, bytes, width_, height_, bytesPerLine_, slot.image);
  if (!converted) {
    skipFrame(converted.error().message);
    return false;
  }
  frame.bgr = slot.image;
  frame.lease = slot.lease();
  if ((buffer.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC &&
      (buffer.timestamp.tv_sec != 0 || buffer.timestamp.tv_usec != 0)) {
    frame.timestampUs = int64_t(buffer.timestamp.tv_sec) * 1000000 + buffer.timestamp.tv_usec;
  } else {
    frame.timestampUs = core::monotonicNowUs();
  }
  if (!sessionStarted_) {
    sessionFirstSequence_ = buffer.sequence;
    sessionStarted_ = true;
  }
  // Unsigned difference: correct across the 32-bit wrap of the driver's counter.
  frame.seq = seqBase_ + int64_t(uint32_t(buffer.sequence - sessionFirstSequence_));
  lastSeq_ = frame.seq;
  return true;
}

core::Result<std::optional<Frame>> V4l2Source::next() {
  if (interrupted_.load()) return std::nullopt;
  if (fd_ < 0 && !reconnect()) return std::nullopt;
  int waitedMs = 0;
  while (!interrupted_.load()) {
    pollfd fds[2] = {{fd_, POLLIN, 0}, {wakeFd_, POLLIN, 0}};
    const int r = ::poll(fds, 2, kStallWarningMs);
    if (r < 0) {
      if (errno == EINTR) continue;
      return core::fail(fmt::format("{}: poll failed: {}", config_.device, std::strerror(errno)));
    }
    if (interrupted_.load() || (fds[1].revents & POLLIN)) return std::nullopt;
    if (r == 0) {
      waitedMs += kStallWarningMs;
      spdlog::warn("{}: no frame for {} ms", config_.device, waitedMs);
      continue;
    }
    if (fds[0].revents & (POLLERR | POLLHUP | POLLNVAL)) {
      lost("poll reported an error on the device");
      if (!reconnect()) return std::nullopt;
      continue;
    }
    if (!(fds[0].revents & POLLIN)) continue;

    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &buffer) < 0) {
      if (errno == EAGAIN) continue;
      if (isDeviceGone(errno)) {
        lost(fmt::format("VIDIOC_DQBUF: {}", std::strerror(errno)));
        if (!reconnect()) return std::nullopt;
        continue;
      }
      return core::fail(fmt::format("{}: cannot dequeue a frame (VIDIOC_DQBUF: {})", config_.device,
                                    std::strerror(errno)));
    }
    waitedMs = 0;
    Frame frame;
    const bool usable = convert(buffer, frame);  // copies out of the buffer before requeueing
    if (xioctl(fd_, VIDIOC_QBUF, &buffer) < 0) {
      if (isDeviceGone(errno)) {
        // Deliver what we have; the next poll() reports the loss.
        if (!usable) {
          lost(fmt::format("VIDIOC_QBUF: {}", std::strerror(errno)));
          if (!reconnect()) return std::nullopt;
          continue;
        }
      } else {
        spdlog::warn("{}: cannot requeue buffer {} (VIDIOC_QBUF: {})", config_.device, buffer.index,
                     std::strerror(errno));
      }
    }
    if (!usable) continue;
    frame.arrivalUs = core::monotonicNowUs();
    return frame;
  }
  return std::nullopt;
}

void V4l2Source::interrupt() {
  interrupted_ = true;
  const uint64_t one = 1;
  // The eventfd is non-blocking; a counter that is already non-zero keeps it readable.
  [[maybe_unused]] ssize_t written = ::write(wakeFd_, &one, sizeof one);
}

std::string V4l2Source::describe() const {
  std::lock_guard lock(descriptionMutex_);
  return description_;
}

void V4l2Source::setDescription(std::string text) {
  std::lock_guard lock(descriptionMutex_);
  description_ = std::move(text);
}

}  // namespace mimic::capture
