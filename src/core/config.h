// The effective configuration: defaults live here in code, config/mimic.toml overrides them.
//
// loadConfig() validates every key it reads and rejects unknown ones; an error names the
// file, the key and the line, e.g.
//   config/mimic.toml:7: camera.fps: expected an integer in [1, 240], got "fast"
#pragma once

#include <cstdint>
#include <string>

#include "core/error.h"

namespace mimic::core {

struct CameraConfig {
  std::string device = "/dev/video0";
  int width = 640;
  int height = 480;
  int fps = 30;
  std::string format = "auto";  // "auto" (MJPEG if offered, else YUYV), "yuyv", "mjpeg"
  int buffers = 4;              // mmap streaming buffers
  int reconnectIntervalMs = 1000;
};

struct PipelineConfig {
  int queueCapacity = 8;        // replay: blocking queue depth between stages
  // replay: "auto" (realtime in a window, fast headless), "fast" or "realtime"
  std::string pacing = "auto";
};

struct TrackerConfig {
  std::string landmarkModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  int redetectInterval = 10;  // frames between detector checks while tracking
  int minFacePx = 40;         // faces smaller than this (box side) are ignored
  int detectMaxSidePx = 640;  // frames are downscaled to this for full-frame detection
};

struct OutputConfig {
  std::string recordingsDir = "recordings";
  // Headless video output: "auto" (H.264 where an encoder exists, else MPEG-4 Part 2) or a FourCC
  std::string codec = "auto";
};

struct Config {
  CameraConfig camera;
  PipelineConfig pipeline;
  TrackerConfig tracker;
  OutputConfig output;
};

// Parses and validates a TOML file. Missing keys keep their defaults.
Result<Config> loadConfig(const std::string& path);

// Same, from text; `sourceName` is the name used in error messages.
Result<Config> parseConfig(const std::string& text, const std::string& sourceName);

// The config as TOML, every key present (what `mimic config --print` shows).
std::string toToml(const Config& config);

}  // namespace mimic::core
