// fake_v4l2: an LD_PRELOAD shim (tests only) that presents a fake V4L2 webcam to the real
// V4l2Source code and plays a recording into its mmap streaming buffers.
//
// It intercepts open/open64/openat/openat64/__open_2/__open64_2 of one path, and ioctl, mmap,
// mmap64, munmap and close on the fds it returned (V4l2Source calls nothing else on the device:
// no stat, checked with strace); everything else goes to libc (dlsym(RTLD_NEXT)). The fd
// handed out is the read end of a pipe: a producer thread writes one byte per filled buffer
// (and one per simulated spurious wake-up), so the caller's real poll() works unchanged and
// DQBUF on an empty queue is a natural EAGAIN (the device must be opened O_NONBLOCK, as
// V4l2Source does; a blocking open fails with EINVAL). Buffers live in a memfd that the shim
// and the caller both map (MAP_SHARED), so munmap of the caller's view needs no care.
// Like a UVC driver: the only size offered is the configured one (S_FMT adjusts to it), S_FMT
// with a pixel format not offered substitutes the first offered one, the frame rate is fixed
// (S_PARM reports it), a tick with no queued buffer drops the frame (the sequence still
// advances), timestamps are CLOCK_MONOTONIC at fill (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC), and
// REQBUFS 0 with buffers still mapped is EBUSY. Buffer sequence n holds recording frame
// n % frames (the sequence restarts at 0 at each STREAMON).
//
// Environment (read at the first open after load or after mimic_fake_v4l2_reset()):
//   MIMIC_FAKE_V4L2_DEVICE       path of the fake device (default /dev/video-mimic-fake)
//   MIMIC_FAKE_V4L2_VIDEO        recording to play (required: without it open fails, ENXIO)
//   MIMIC_FAKE_V4L2_FORMATS      formats offered, in order: mjpeg, yuyv, h264, nv12 (default
//                                "mjpeg,yuyv"); only mjpeg and yuyv carry pictures
//   MIMIC_FAKE_V4L2_SIZE         WxH offered (default the recording's size; frames are resized)
//   MIMIC_FAKE_V4L2_FPS          frame rate (default 30)
//   MIMIC_FAKE_V4L2_MAX_FRAMES   frames of the recording used (default 300)
//   MIMIC_FAKE_V4L2_LOOP         1 (default) loops the recording; 0: no frames after the last
//   MIMIC_FAKE_V4L2_NO_DHT       1: MJPEG frames without Huffman tables (as many webcams send)
//   MIMIC_FAKE_V4L2_STRIDE_PAD   extra bytes at the end of each YUYV row (default 0)
//   MIMIC_FAKE_V4L2_EAGAIN_EVERY / _EAGAIN_BURST  every N ticks, K spurious wake-ups (poll says
//                                readable, DQBUF says EAGAIN); burst default 3
//   MIMIC_FAKE_V4L2_JITTER_MS    frame intervals uniform in [T-J, T+J] ms (at least 1 ms)
//   MIMIC_FAKE_V4L2_SLOW_EVERY / _SLOW_MS  every N-th frame comes M ms late
//   MIMIC_FAKE_V4L2_ERROR_EVERY  every N-th frame (sequence N-1, 2N-1, ...) is flagged
//                                V4L2_BUF_FLAG_ERROR
//   MIMIC_FAKE_V4L2_DISCONNECT_AFTER  the device vanishes after N frames filled in a session
//   MIMIC_FAKE_V4L2_DISCONNECTS  how many times it vanishes (default 1)
//   MIMIC_FAKE_V4L2_GONE_MS      how long it stays away (default 1000): open fails with ENOENT,
//                                every ioctl and mmap on the old fd with ENODEV
//   MIMIC_FAKE_V4L2_DISCONNECT_MODE  hup (default: poll reports POLLHUP, as an unplugged UVC
//                                camera) or dqbuf (poll says readable, DQBUF fails with ENODEV)
//   MIMIC_FAKE_V4L2_ABSENT_MS    the device appears only this long after the configuration and
//                                recording are read, at the first open (a camera plugged in
//                                later; open fails with ENOENT)
//   MIMIC_FAKE_V4L2_LOG          1: one stderr line per event (open, streamon, vanish, ...)
// Tests reach the counters through the C functions at the end (dlsym(RTLD_DEFAULT, ...)).
// Reading these variables, decoding the recording and encoding frames: fake_v4l2_media.*.
#undef _FORTIFY_SOURCE  // this file defines open(); fortify would make it an inline wrapper
#include <dlfcn.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <opencv2/core/mat.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fake_v4l2_api.h"
#include "fake_v4l2_media.h"

namespace {

using Clock = std::chrono::steady_clock;  // CLOCK_MONOTONIC on Linux

template <typename F>
F real(const char* name) {
  return reinterpret_cast<F>(::dlsym(RTLD_NEXT, name));
}
using IoctlFn = int (*)(int, unsigned long, ...);
using MmapFn = void* (*)(void*, size_t, int, int, int, off_t);
using MunmapFn = int (*)(void*, size_t);
using CloseFn = int (*)(int);
CloseFn realClose() {
  static CloseFn fn = real<CloseFn>("close");
  return fn;
}
MmapFn realMmap() {
  static MmapFn fn = real<MmapFn>("mmap");
  return fn;
}
MunmapFn realMunmap() {
  static MunmapFn fn = real<MunmapFn>("munmap");
  return fn;
}

std::string devicePath() {
  const char* v = std::getenv("MIMIC_FAKE_V4L2_DEVICE");
  return v && *v ? v : "/dev/video-mimic-fake";
}
int64_t nowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch())
      .count();
}

struct Buffer {
  size_t offset = 0;
  bool queued = false;  // owned by the driver (queued or done)
  bool dequeued = false;  // handed to the caller by DQBUF and not queued again yet
  v4l2_buffer meta{};
};

struct Device {
  int fd = -1;        // read end of the pipe: what the caller polls
  int signalFd = -1;  // write end: one byte per done buffer or spurious wake-up
  bool dead = false;  // vanished: every call but close fails with ENODEV
  uint32_t fourcc = 0;
  int width = 0, height = 0, bytesPerLine = 0;
  size_t sizeImage = 0, stride = 0;
  int memfd = -1;
  uint8_t* mem = nullptr;
  size_t memSize = 0;
  std::vector<Buffer> buffers;
  std::deque<uint32_t> incoming, done;
  std::vector<std::vector<uint8_t>> encoded;  // per recording frame, in `fourcc`
  bool streaming = false, stopProducer = false;
  std::thread producer;
  std::condition_variable_any wake;  // waits on gMutex (a ShimMutex)
  uint32_t sequence = 0;
  int64_t filled = 0;
};

// gMutex guards the devices, mappings and counters; the interposed calls take it only when a
// fake fd or mapping exists (the atomics). gLoadMutex guards loading the configuration and
// the recording, which runs without gMutex: decoding calls open/close/mmap itself.
// gMutex counts, per thread, how often it is held: the interposed munmap, mmap, ioctl and close
// go straight to libc when their thread already holds it. A sanitizer reporting on a thread
// inside the fake (the producer holds gMutex nearly always) munmaps and closes its own memory
// and files while symbolising; taking gMutex again there deadlocked the process (seen under
// ThreadSanitizer). The fake's own calls made with gMutex held go to libc directly anyway.
thread_local int tShimLockDepth = 0;
struct ShimMutex {
  std::mutex m;
  void lock() {
    m.lock();
    ++tShimLockDepth;
  }
  bool try_lock() {
    if (!m.try_lock()) return false;
    ++tShimLockDepth;
    return true;
  }
  void unlock() {
    --tShimLockDepth;
    m.unlock();
  }
};
ShimMutex gMutex;
std::mutex gLoadMutex;
std::atomic<int> gDeviceCount{0}, gMappingCount{0};
bool gConfigLoaded = false;
// Never destroyed: a producer thread may still run while the process exits.
fake_v4l2::Config& gConfig = *new fake_v4l2::Config;
std::vector<cv::Mat>& gFrames = *new std::vector<cv::Mat>;  // the recording, BGR, offered size
std::map<int, Device*>& gDevices = *new std::map<int, Device*>;
auto& gMappings = *new std::map<uintptr_t, std::pair<size_t, Device*>>;  // the caller's views
MimicFakeV4l2Stats gStats{};
int64_t gGoneUntilUs = 0;
int gVanished = 0;

void logf(const char* format, ...) {
  if (!gConfig.log) return;
  va_list args;
  va_start(args, format);
  std::fprintf(stderr, "fake_v4l2: ");
  std::vfprintf(stderr, format, args);
  std::fputc('\n', stderr);
  va_end(args);
}

// Reads the configuration and the recording (called with gLoadMutex, not gMutex, held).
// The absence starts once the recording is loaded: decoding it takes several seconds under
// ThreadSanitizer, which outlasted a window started before it (the first open found the camera).
bool loadConfig() {
  const int absentMs = fake_v4l2::readConfig(gConfig);
  if (!fake_v4l2::loadRecording(gConfig, gFrames)) return false;
  if (absentMs > 0) {
    std::lock_guard lock(gMutex);
    gGoneUntilUs = nowUs() + int64_t(absentMs) * 1000;
  }
  return true;
}

void encodeFrames(Device& d) {
  d.encoded.assign(gFrames.size(), {});
  for (size_t i = 0; i < gFrames.size(); ++i)
    d.encoded[i] = fake_v4l2::encodeFrame(gFrames[i], d.fourcc, d.bytesPerLine, gConfig.noDht);
}

void wakeReader(Device& d) {
  const char byte = 1;
  if (d.signalFd >= 0 && ::write(d.signalFd, &byte, 1) != 1) ++gStats.signalOverflows;
}

void vanish(Device& d) {
  d.dead = true;
  ++gVanished;
  ++gStats.disconnects;
  gStats.goneAtUs = nowUs();
  gGoneUntilUs = gStats.goneAtUs + int64_t(gConfig.goneMs) * 1000;
  gStats.backAtUs = gGoneUntilUs;
  logf("%s vanishes for %d ms (%s)", devicePath().c_str(), gConfig.goneMs,
       gConfig.disconnectByDqbuf ? "DQBUF fails" : "poll hangs up");
  if (gConfig.disconnectByDqbuf) {
    wakeReader(d);
  } else {
    realClose()(d.signalFd);  // the reader sees POLLHUP
    d.signalFd = -1;
  }
}

void produce(Device* dp) {
  Device& d = *dp;
  std::unique_lock lock(gMutex);
  std::mt19937 random(12345);
  const double intervalMs = 1000.0 / gConfig.fps;
  auto next = Clock::now();
  for (int64_t tick = 0; !d.stopProducer; ++tick) {
    double waitMs = intervalMs;
    if (gConfig.jitterMs > 0)
      waitMs = std::max(1.0, intervalMs + std::uniform_real_distribution<double>(
                                              -gConfig.jitterMs, gConfig.jitterMs)(random));
    if (gConfig.slowEvery > 0 && tick > 0 && tick % gConfig.slowEvery == 0)
      waitMs += gConfig.slowMs;
    next += std::chrono::microseconds(int64_t(waitMs * 1000));
    d.wake.wait_until(lock, next, [&] { return d.stopProducer; });
    if (d.stopProducer) break;
    if (gConfig.eagainEvery > 0 && tick > 0 && tick % gConfig.eagainEvery == 0) {
      for (int k = 0; k < gConfig.eagainBurst; ++k) wakeReader(d);
      gStats.spuriousWakeups += gConfig.eagainBurst;
    }
    if (gConfig.disconnectAfter > 0 && d.filled >= gConfig.disconnectAfter &&
        gVanished < gConfig.disconnects) {
      vanish(d);
      return;
    }
    if (!gConfig.loop && d.sequence >= d.encoded.size()) continue;  // the recording has ended
    if (d.incoming.empty()) {  // the caller holds every buffer: the frame is lost
      ++d.sequence;
      ++gStats.framesDropped;
      continue;
    }
    const uint32_t index = d.incoming.front();
    d.incoming.pop_front();
    Buffer& b = d.buffers[index];
    const std::vector<uint8_t>& data = d.encoded[d.sequence % d.encoded.size()];
    const size_t bytes = std::min(data.size(), d.sizeImage);
    std::memcpy(d.mem + b.offset, data.data(), bytes);
    const int64_t t = nowUs();
    b.meta.bytesused = uint32_t(bytes);
    b.meta.flags = V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_DONE | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC |
                   V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
    ++d.filled;
    if (gConfig.errorEvery > 0 && (d.sequence + 1) % gConfig.errorEvery == 0) {
      b.meta.flags |= V4L2_BUF_FLAG_ERROR;
      ++gStats.errorBuffers;
    }
    b.meta.timestamp = {t / 1000000, t % 1000000};
    b.meta.sequence = d.sequence++;
    b.meta.field = V4L2_FIELD_NONE;
    d.done.push_back(index);
    ++gStats.framesFilled;
    wakeReader(d);
  }
}

void stopStreaming(Device& d, std::unique_lock<ShimMutex>& lock) {
  if (d.producer.joinable()) {
    d.stopProducer = true;
    d.wake.notify_all();
    lock.unlock();
    d.producer.join();
    lock.lock();
  }
  d.streaming = false;
  d.incoming.clear();
  d.done.clear();
  for (Buffer& b : d.buffers) {
    if (b.dequeued) ++gStats.heldAtStreamoff;
    b.queued = b.dequeued = false;
    b.meta.flags = V4L2_BUF_FLAG_MAPPED;
  }
  char drain[256];
  while (::read(d.fd, drain, sizeof drain) > 0) {
  }
}

bool hasMappings(const Device& d) {
  for (const auto& m : gMappings)
    if (m.second.second == &d) return true;
  return false;
}

void freeBuffers(Device& d) {
  if (d.mem) realMunmap()(d.mem, d.memSize);
  if (d.memfd >= 0) realClose()(d.memfd);
  d.mem = nullptr;
  d.memfd = -1;
  d.memSize = 0;
  d.buffers.clear();
}

int fail(int error) {
  errno = error;
  return -1;
}

int fakeOpen(int flags) {
  {
    std::lock_guard load(gLoadMutex);  // (re)loaded only with no device open
    if (!gConfigLoaded) {
      if (!loadConfig()) return fail(ENXIO);
      gConfigLoaded = true;
    }
  }
  std::unique_lock lock(gMutex);
  if (nowUs() < gGoneUntilUs) {
    ++gStats.opensWhileGone;
    return fail(ENOENT);
  }
  if (!(flags & O_NONBLOCK)) {  // a blocking DQBUF would have to wait without gMutex
    std::fprintf(stderr, "fake_v4l2: only O_NONBLOCK opens are supported\n");
    return fail(EINVAL);
  }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) < 0) return -1;
  auto* d = new Device;
  d->fd = fds[0];
  d->signalFd = fds[1];
  gDevices[d->fd] = d;
  ++gDeviceCount;
  ++gStats.opens;
  logf("open %s -> fd %d", devicePath().c_str(), d->fd);
  return d->fd;
}

void setFormat(Device& d, v4l2_format& f) {
  uint32_t fourcc = f.fmt.pix.pixelformat;
  bool offered = false;
  for (const fake_v4l2::Format& o : gConfig.formats) offered = offered || o.fourcc == fourcc;
  if (!offered) fourcc = gConfig.formats.empty() ? V4L2_PIX_FMT_YUYV : gConfig.formats[0].fourcc;
  d.fourcc = fourcc;
  d.width = gConfig.width;
  d.height = gConfig.height;
  const bool yuyv = fourcc == V4L2_PIX_FMT_YUYV;
  d.bytesPerLine = yuyv ? 2 * d.width + gConfig.stridePad : 0;
  d.sizeImage = yuyv ? size_t(d.bytesPerLine) * d.height : size_t(d.width) * d.height * 2;
  f.fmt.pix = {};
  f.fmt.pix.width = uint32_t(d.width);
  f.fmt.pix.height = uint32_t(d.height);
  f.fmt.pix.pixelformat = fourcc;
  f.fmt.pix.field = V4L2_FIELD_NONE;
  f.fmt.pix.bytesperline = uint32_t(d.bytesPerLine);
  f.fmt.pix.sizeimage = uint32_t(d.sizeImage);
  f.fmt.pix.colorspace = yuyv ? V4L2_COLORSPACE_SMPTE170M : V4L2_COLORSPACE_JPEG;
}

int requestBuffers(Device& d, v4l2_requestbuffers& r) {
  if (r.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r.memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
  if (d.streaming) return fail(EBUSY);
  if (hasMappings(d)) {
    ++gStats.busyReqbufs;  // a real driver refuses to free buffers that are still mapped
    return fail(EBUSY);
  }
  freeBuffers(d);
  if (r.count == 0) return 0;
  if (d.sizeImage == 0) return fail(EINVAL);  // no S_FMT yet
  r.count = std::clamp<uint32_t>(r.count, 2, 8);
  const size_t page = size_t(::sysconf(_SC_PAGESIZE));
  d.stride = (d.sizeImage + page - 1) / page * page;
  d.memSize = d.stride * r.count;
  d.memfd = ::memfd_create("fake_v4l2", MFD_CLOEXEC);
  if (d.memfd < 0 || ::ftruncate(d.memfd, off_t(d.memSize)) < 0) return -1;
  void* mem = realMmap()(nullptr, d.memSize, PROT_READ | PROT_WRITE, MAP_SHARED, d.memfd, 0);
  if (mem == MAP_FAILED) return -1;
  d.mem = static_cast<uint8_t*>(mem);
  d.buffers.resize(r.count);
  for (uint32_t i = 0; i < r.count; ++i) {
    Buffer& b = d.buffers[i];
    b.offset = i * d.stride;
    b.meta = {};
    b.meta.index = i;
    b.meta.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.meta.memory = V4L2_MEMORY_MMAP;
    b.meta.length = uint32_t(d.sizeImage);
    b.meta.m.offset = uint32_t(b.offset);
  }
  return 0;
}

int fakeIoctl(Device& d, unsigned long request, void* arg, std::unique_lock<ShimMutex>& lock) {
  if (d.dead) return fail(ENODEV);
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto& cap = *static_cast<v4l2_capability*>(arg);
      cap = {};
      std::snprintf(reinterpret_cast<char*>(cap.driver), sizeof cap.driver, "fake_v4l2");
      std::snprintf(reinterpret_cast<char*>(cap.card), sizeof cap.card, "mimic fake camera");
      std::snprintf(reinterpret_cast<char*>(cap.bus_info), sizeof cap.bus_info, "fake:mimic");
      cap.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      cap.capabilities = cap.device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto& desc = *static_cast<v4l2_fmtdesc*>(arg);
      if (desc.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || desc.index >= gConfig.formats.size())
        return fail(EINVAL);
      const fake_v4l2::Format& f = gConfig.formats[desc.index];
      desc.pixelformat = f.fourcc;
      desc.flags = f.fourcc == V4L2_PIX_FMT_YUYV ? 0 : V4L2_FMT_FLAG_COMPRESSED;
      std::snprintf(reinterpret_cast<char*>(desc.description), sizeof desc.description, "%s",
                    f.description);
      return 0;
    }
    case VIDIOC_S_FMT:
    case VIDIOC_TRY_FMT: {
      auto& f = *static_cast<v4l2_format*>(arg);
      if (f.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (request == VIDIOC_S_FMT && !d.buffers.empty()) return fail(EBUSY);
      Device scratch;
      setFormat(request == VIDIOC_S_FMT ? d : scratch, f);
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto& p = *static_cast<v4l2_streamparm*>(arg);
      if (p.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      p.parm.capture = {};
      p.parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p.parm.capture.timeperframe = {1, uint32_t(gConfig.fps)};
      return 0;
    }
    case VIDIOC_REQBUFS:
      return requestBuffers(d, *static_cast<v4l2_requestbuffers*>(arg));
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF: {
      auto& b = *static_cast<v4l2_buffer*>(arg);
      if (b.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b.memory != V4L2_MEMORY_MMAP ||
          b.index >= d.buffers.size())
        return fail(EINVAL);
      Buffer& mine = d.buffers[b.index];
      if (request == VIDIOC_QBUF) {
        if (mine.queued) return fail(EINVAL);
        if (mine.dequeued) ++gStats.requeues;
        mine.dequeued = false;
        mine.queued = true;
        mine.meta.flags = V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_QUEUED;
        d.incoming.push_back(b.index);
        ++gStats.qbufs;
      }
      b = mine.meta;
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto& b = *static_cast<v4l2_buffer*>(arg);
      if (b.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b.memory != V4L2_MEMORY_MMAP)
        return fail(EINVAL);
      if (!d.streaming) return fail(EINVAL);
      char byte;
      [[maybe_unused]] ssize_t got = ::read(d.fd, &byte, 1);  // one wake-up consumed
      if (d.done.empty()) {
        ++gStats.eagains;
        return fail(EAGAIN);
      }
      Buffer& mine = d.buffers[d.done.front()];
      d.done.pop_front();
      mine.queued = false;
      mine.dequeued = true;
      b = mine.meta;
      ++gStats.dqbufs;
      return 0;
    }
    case VIDIOC_STREAMON: {
      if (d.buffers.empty()) return fail(EINVAL);
      if (d.streaming) return 0;
      encodeFrames(d);
      d.streaming = true;
      d.stopProducer = false;
      d.sequence = 0;
      d.filled = 0;
      d.producer = std::thread(produce, &d);
      ++gStats.streamons;
      logf("streamon %dx%d fourcc %08x, %zu buffers", d.width, d.height, d.fourcc,
           d.buffers.size());
      return 0;
    }
    case VIDIOC_STREAMOFF:
      stopStreaming(d, lock);
      return 0;
    default:
      return fail(ENOTTY);
  }
}

bool isFakePath(const char* path) { return path && devicePath() == path; }

Device* deviceOf(int fd) {
  auto it = gDevices.find(fd);
  return it == gDevices.end() ? nullptr : it->second;
}

}  // namespace

extern "C" {

#define MIMIC_EXPORT __attribute__((visibility("default")))
// open and friends: the fake path is served here, anything else goes to libc with its mode.
#define MIMIC_OPEN(name, params, args)               \
  MIMIC_EXPORT int name params {                     \
    mode_t mode = 0;                                 \
    if (flags & (O_CREAT | O_TMPFILE)) {             \
      va_list list;                                  \
      va_start(list, flags);                         \
      mode = va_arg(list, mode_t);                   \
      va_end(list);                                  \
    }                                                \
    if (isFakePath(path)) return fakeOpen(flags);    \
    static auto fn = real<decltype(&::name)>(#name); \
    return fn args;                                  \
  }
MIMIC_OPEN(open, (const char* path, int flags, ...), (path, flags, mode))
MIMIC_OPEN(open64, (const char* path, int flags, ...), (path, flags, mode))
MIMIC_OPEN(openat, (int dir, const char* path, int flags, ...), (dir, path, flags, mode))
MIMIC_OPEN(openat64, (int dir, const char* path, int flags, ...), (dir, path, flags, mode))
MIMIC_EXPORT int __open_2(const char* path, int flags) {  // _FORTIFY_SOURCE's open
  if (isFakePath(path)) return fakeOpen(flags);
  static auto fn = real<int (*)(const char*, int)>("__open_2");
  return fn(path, flags);
}
MIMIC_EXPORT int __open64_2(const char* path, int flags) {
  if (isFakePath(path)) return fakeOpen(flags);
  static auto fn = real<int (*)(const char*, int)>("__open64_2");
  return fn(path, flags);
}

MIMIC_EXPORT int ioctl(int fd, unsigned long request, ...) {
  va_list args;
  va_start(args, request);
  void* arg = va_arg(args, void*);
  va_end(args);
  if (tShimLockDepth == 0 && gDeviceCount.load() > 0) {
    std::unique_lock lock(gMutex);
    if (Device* d = deviceOf(fd)) return fakeIoctl(*d, request, arg, lock);
  }
  static IoctlFn fn = real<IoctlFn>("ioctl");
  return fn(fd, request, arg);
}

MIMIC_EXPORT void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  if (fd >= 0 && tShimLockDepth == 0 && gDeviceCount.load() > 0) {
    std::unique_lock lock(gMutex);
    if (Device* d = deviceOf(fd)) {
      if (d->dead) return errno = ENODEV, MAP_FAILED;
      const auto b = std::find_if(d->buffers.begin(), d->buffers.end(),
                                  [&](const Buffer& x) { return off_t(x.offset) == offset; });
      if (b == d->buffers.end() || length > d->stride || !(flags & MAP_SHARED))
        return errno = EINVAL, MAP_FAILED;
      void* view = realMmap()(addr, length, prot, flags, d->memfd, offset);
      if (view != MAP_FAILED) {
        gMappings[uintptr_t(view)] = {length, d};
        gMappingCount = int(gMappings.size());
      }
      return view;
    }
  }
  return realMmap()(addr, length, prot, flags, fd, offset);
}
MIMIC_EXPORT void* mmap64(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  return mmap(addr, length, prot, flags, fd, offset);
}

MIMIC_EXPORT int munmap(void* addr, size_t length) {
  if (tShimLockDepth == 0 && gMappingCount.load() > 0) {
    std::lock_guard lock(gMutex);
    gMappings.erase(uintptr_t(addr));
    gMappingCount = int(gMappings.size());
  }
  return realMunmap()(addr, length);
}

MIMIC_EXPORT int close(int fd) {
  if (fd >= 0 && tShimLockDepth == 0 && gDeviceCount.load() > 0) {
    std::unique_lock lock(gMutex);
    if (Device* d = deviceOf(fd)) {
      stopStreaming(*d, lock);
      for (auto it = gMappings.begin(); it != gMappings.end();)  // a closed fd keeps its views
        it = it->second.second == d ? (++gStats.mappingsLeftAtClose, gMappings.erase(it)) : ++it;
      gMappingCount = int(gMappings.size());
      freeBuffers(*d);
      if (d->signalFd >= 0) realClose()(d->signalFd);
      gDevices.erase(fd);
      --gDeviceCount;
      delete d;
      ++gStats.closes;
      logf("close fd %d", fd);
      return realClose()(fd);
    }
  }
  return realClose()(fd);
}

MIMIC_EXPORT int mimic_fake_v4l2_loaded(void) { return 1; }

MIMIC_EXPORT void mimic_fake_v4l2_reset(void) {
  std::lock_guard lock(gMutex);
  gConfigLoaded = false;
  gStats = {};
  gGoneUntilUs = 0;
  gVanished = 0;
}

MIMIC_EXPORT void mimic_fake_v4l2_stats(MimicFakeV4l2Stats* out) {
  std::lock_guard lock(gMutex);
  *out = gStats;
  out->openDevices = int64_t(gDevices.size());
  out->liveMappings = int64_t(gMappings.size());
}

}  // extern "C"
