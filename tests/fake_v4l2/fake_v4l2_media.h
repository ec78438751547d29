// The fake camera's configuration (MIMIC_FAKE_V4L2_* variables, listed in fake_v4l2.cpp) and
// its pictures: the recording decoded to BGR, and each frame in the wire format of the
// negotiated pixel format (JPEG for MJPEG, BT.601 limited-range YUYV 4:2:2).
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace fake_v4l2 {

struct Format {
  uint32_t fourcc;
  const char* name;  // as in MIMIC_FAKE_V4L2_FORMATS
  const char* description;
};

struct Config {
  std::string video;
  std::vector<Format> formats;  // offered, in order
  int width = 0, height = 0, fps = 30, maxFrames = 300, stridePad = 0;
  bool loop = true, noDht = false, log = false;
  int eagainEvery = 0, eagainBurst = 3, jitterMs = 0, slowEvery = 0, slowMs = 0, errorEvery = 0;
  int disconnectAfter = 0, disconnects = 1, goneMs = 1000;
  bool disconnectByDqbuf = false;
};

// Fills `config` from the environment; returns MIMIC_FAKE_V4L2_ABSENT_MS (0 when unset).
int readConfig(Config& config);

// Decodes up to config.maxFrames frames of config.video at config.width x config.height
// (set to the recording's size, width made even, when 0). False, with a message on stderr,
// when the variable is unset or nothing decodes.
bool loadRecording(Config& config, std::vector<cv::Mat>& frames);

// One frame as the camera sends it in `fourcc` (MJPEG: a JPEG, without DHT when `noDht`;
// YUYV: bytesPerLine * rows bytes); empty for the formats that carry no picture here.
std::vector<uint8_t> encodeFrame(const cv::Mat& bgr, uint32_t fourcc, int bytesPerLine, bool noDht);

}  // namespace fake_v4l2
