// The fake camera's configuration and pictures (see fake_v4l2_media.h).
#include "fake_v4l2_media.h"

#include <linux/videodev2.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace fake_v4l2 {
namespace {

const Format kFormats[] = {{V4L2_PIX_FMT_MJPEG, "mjpeg", "Motion-JPEG"},
                           {V4L2_PIX_FMT_YUYV, "yuyv", "YUYV 4:2:2"},
                           {V4L2_PIX_FMT_H264, "h264", "H.264"},
                           {V4L2_PIX_FMT_NV12, "nv12", "Y/CbCr 4:2:0"}};

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}
std::string envString(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

// BT.601 limited range, as UVC cameras send it (the inverse of capture/pixel_convert.h).
void bgrToYuyv(const cv::Mat& bgr, int bytesPerLine, std::vector<uint8_t>& out) {
  out.assign(size_t(bytesPerLine) * bgr.rows, 0);
  auto clamp = [](double v) { return uint8_t(std::clamp(std::lround(v), 0L, 255L)); };
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    uint8_t* o = out.data() + size_t(y) * bytesPerLine;
    for (int x = 0; x + 1 < bgr.cols; x += 2, p += 6, o += 4) {
      double r[2], g[2], b[2];
      for (int i = 0; i < 2; ++i) {
        b[i] = p[3 * i] / 255.0, g[i] = p[3 * i + 1] / 255.0, r[i] = p[3 * i + 2] / 255.0;
        o[2 * i] = clamp(16 + 65.481 * r[i] + 128.553 * g[i] + 24.966 * b[i]);
      }
      const double rm = (r[0] + r[1]) / 2, gm = (g[0] + g[1]) / 2, bm = (b[0] + b[1]) / 2;
      o[1] = clamp(128 - 37.797 * rm - 74.203 * gm + 112.0 * bm);
      o[3] = clamp(128 + 112.0 * rm - 93.786 * gm - 18.214 * bm);
    }
  }
}

// Drops the DHT segments (FF C4) of a JPEG's header, as webcams that rely on T.81 K.3 do.
std::vector<uint8_t> stripDht(const std::vector<uint8_t>& jpeg) {
  std::vector<uint8_t> out(jpeg.begin(), jpeg.begin() + 2);
  size_t i = 2;
  while (i + 4 <= jpeg.size() && jpeg[i] == 0xFF) {
    const uint8_t marker = jpeg[i + 1];
    const size_t length = size_t(jpeg[i + 2]) << 8 | jpeg[i + 3];
    if (marker == 0xDA) break;  // SOS: the rest is entropy-coded data
    if (marker != 0xC4) out.insert(out.end(), jpeg.begin() + i, jpeg.begin() + i + 2 + length);
    i += 2 + length;
  }
  out.insert(out.end(), jpeg.begin() + std::min(i, jpeg.size()), jpeg.end());
  return out;
}

}  // namespace

int readConfig(Config& c) {
  c = Config{};
  c.video = envString("MIMIC_FAKE_V4L2_VIDEO", "");
  const std::string list = envString("MIMIC_FAKE_V4L2_FORMATS", "mjpeg,yuyv");
  for (size_t start = 0; start <= list.size();) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    for (const Format& f : kFormats)
      if (name == f.name) c.formats.push_back(f);
    start = comma + 1;
  }
  std::sscanf(envString("MIMIC_FAKE_V4L2_SIZE", "").c_str(), "%dx%d", &c.width, &c.height);
  c.fps = std::max(1, envInt("MIMIC_FAKE_V4L2_FPS", 30));
  c.maxFrames = std::max(1, envInt("MIMIC_FAKE_V4L2_MAX_FRAMES", 300));
  c.stridePad = std::max(0, envInt("MIMIC_FAKE_V4L2_STRIDE_PAD", 0));
  c.loop = envInt("MIMIC_FAKE_V4L2_LOOP", 1) != 0;
  c.noDht = envInt("MIMIC_FAKE_V4L2_NO_DHT", 0) != 0;
  c.log = envInt("MIMIC_FAKE_V4L2_LOG", 0) != 0;
  c.eagainEvery = envInt("MIMIC_FAKE_V4L2_EAGAIN_EVERY", 0);
  c.eagainBurst = envInt("MIMIC_FAKE_V4L2_EAGAIN_BURST", 3);
  c.jitterMs = envInt("MIMIC_FAKE_V4L2_JITTER_MS", 0);
  c.slowEvery = envInt("MIMIC_FAKE_V4L2_SLOW_EVERY", 0);
  c.slowMs = envInt("MIMIC_FAKE_V4L2_SLOW_MS", 0);
  c.errorEvery = envInt("MIMIC_FAKE_V4L2_ERROR_EVERY", 0);
  c.disconnectAfter = envInt("MIMIC_FAKE_V4L2_DISCONNECT_AFTER", 0);
  c.disconnects = envInt("MIMIC_FAKE_V4L2_DISCONNECTS", 1);
  c.goneMs = envInt("MIMIC_FAKE_V4L2_GONE_MS", 1000);
  c.disconnectByDqbuf = envString("MIMIC_FAKE_V4L2_DISCONNECT_MODE", "hup") == "dqbuf";
  return envInt("MIMIC_FAKE_V4L2_ABSENT_MS", 0);
}

bool loadRecording(Config& c, std::vector<cv::Mat>& frames) {
  frames.clear();
  if (c.video.empty()) {
    std::fprintf(stderr, "fake_v4l2: MIMIC_FAKE_V4L2_VIDEO is not set\n");
    return false;
  }
  cv::VideoCapture capture(c.video);
  cv::Mat frame;
  while (int(frames.size()) < c.maxFrames && capture.read(frame) && !frame.empty()) {
    if (c.width <= 0 || c.height <= 0) {
      c.width = frame.cols & ~1;  // YUYV needs an even width
      c.height = frame.rows;
    }
    cv::Mat sized;
    if (frame.cols == c.width && frame.rows == c.height)
      sized = frame.clone();
    else
      cv::resize(frame, sized, cv::Size(c.width, c.height), 0, 0, cv::INTER_AREA);
    frames.push_back(sized);
  }
  if (frames.empty()) {
    std::fprintf(stderr, "fake_v4l2: cannot read frames from %s\n", c.video.c_str());
    return false;
  }
  return true;
}

std::vector<uint8_t> encodeFrame(const cv::Mat& bgr, uint32_t fourcc, int bytesPerLine,
                                 bool noDht) {
  std::vector<uint8_t> out;
  if (fourcc == V4L2_PIX_FMT_MJPEG) {
    cv::imencode(".jpg", bgr, out, {cv::IMWRITE_JPEG_QUALITY, 92});
    if (noDht) out = stripDht(out);
  } else if (fourcc == V4L2_PIX_FMT_YUYV) {
    bgrToYuyv(bgr, bytesPerLine, out);
  }
  return out;
}

}  // namespace fake_v4l2
