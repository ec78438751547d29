#include "core/config.h"

#include <fstream>
#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>
#include <vector>

namespace mimic::core {
namespace {

std::string where(const std::string& source, const toml::source_region& region) {
  std::ostringstream out;
  out << source;
  if (region.begin.line > 0) out << ":" << region.begin.line;
  return out.str();
}

std::string describe(const toml::node& node) {
  std::ostringstream out;
  if (node.is_string())
    out << '"' << node.as_string()->get() << '"';
  else if (node.is_table())
    out << "a table";
  else if (node.is_array())
    out << "an array";
  else
    node.visit([&](auto&& value) { out << value; });
  return out.str();
}

// A setter validates one node and stores it, or returns the reason it was refused.
using Setter = std::function<std::string(const toml::node&, Config&)>;


template <class Section>
Setter intKey(Section Config::*section, int Section::*field, int lo, int hi) {
  return [=](const toml::node& node, Config& config) -> std::string {
    // Only an integer node is read as one: toml++ converts a float with a plain cast, undefined
    // for a value like 6e52 (found by fuzz/fuzz_config).
    const auto v = node.is_integer() ? node.value<int64_t>() : std::nullopt;
    if (!v || *v < lo || *v > hi)
      return "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
             "], got " + describe(node);
    (config.*section).*field = static_cast<int>(*v);
    return {};
  };
}

template <class Section>
Setter stringKey(Section Config::*section, std::string Section::*field,
                 std::vector<std::string> allowed = {}) {
  return [=](const toml::node& node, Config& config) -> std::string {
    std::string expected = "expected a string";
    if (!allowed.empty()) {
      expected = "expected one of";
      for (size_t i = 0; i < allowed.size(); ++i)
        expected += (i ? ", \"" : " \"") + allowed[i] + "\"";
    }
    if (!node.is_string()) return expected + ", got " + describe(node);
    std::string value = node.as_string()->get();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), value) == allowed.end())
      return expected + ", got " + describe(node);
    if (allowed.empty() && value.empty()) return "expected a non-empty string";
    (config.*section).*field = value;
    return {};
  };
}

const std::map<std::string, std::map<std::string, Setter>>& schema() {
  static const std::map<std::string, std::map<std::string, Setter>> kSchema = {
      {"camera",
       {{"device", stringKey(&Config::camera, &CameraConfig::device)},
        {"width", intKey(&Config::camera, &CameraConfig::width, 16, 8192)},
        {"height", intKey(&Config::camera, &CameraConfig::height, 16, 8192)},
        {"fps", intKey(&Config::camera, &CameraConfig::fps, 1, 240)},
        {"format", stringKey(&Config::camera, &CameraConfig::format, {"auto", "yuyv", "mjpeg"})},
        {"buffers", intKey(&Config::camera, &CameraConfig::buffers, 2, 32)},
        {"reconnect_interval_ms",
         intKey(&Config::camera, &CameraConfig::reconnectIntervalMs, 50, 60000)}}},
      {"pipeline",
       {{"queue_capacity", intKey(&Config::pipeline, &PipelineConfig::queueCapacity, 1, 1024)},
        {"pacing", stringKey(&Config::pipeline, &PipelineConfig::pacing, {"auto", "fast", "realtime"})}}},
      {"tracker",
       {{"landmark_model", stringKey(&Config::tracker, &TrackerConfig::landmarkModel)},
        {"redetect_interval",
         intKey(&Config::tracker, &TrackerConfig::redetectInterval, 1, 1000)},
        {"min_face_px", intKey(&Config::tracker, &TrackerConfig::minFacePx, 8, 4096)},
        {"detect_max_side_px",
         intKey(&Config::tracker, &TrackerConfig::detectMaxSidePx, 64, 8192)}}},
      {"output",
       {{"recordings_dir", stringKey(&Config::output, &OutputConfig::recordingsDir)},
        {"codec", stringKey(&Config::output, &OutputConfig::codec)}}},
  };
  return kSchema;
}

}  // namespace

Result<Config> parseConfig(const std::string& text, const std::string& sourceName) {
  toml::table root;
  try {
    root = toml::parse(text, sourceName);
  } catch (const toml::parse_error& e) {
    return fail(where(sourceName, e.source()) + ": syntax error: " + std::string(e.description()));
  }
  Config config;
  for (const auto& [sectionKey, sectionNode] : root) {
    const std::string section(sectionKey.str());
    auto found = schema().find(section);
    if (found == schema().end())
      return fail(where(sourceName, sectionKey.source()) + ": " + section +
                  ": unknown section");
    const toml::table* table = sectionNode.as_table();
    if (!table)
      return fail(where(sourceName, sectionNode.source()) + ": " + section +
                  ": expected a table, got " + describe(sectionNode));
    for (const auto& [key, node] : *table) {
      const std::string name = section + "." + std::string(key.str());
      auto setter = found->second.find(std::string(key.str()));
      if (setter == found->second.end())
        return fail(where(sourceName, key.source()) + ": " + name + ": unknown key");
      std::string problem = setter->second(node, config);
      if (!problem.empty()) return fail(where(sourceName, node.source()) + ": " + name + ": " + problem);
    }
  }
  return config;
}

Result<Config> loadConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path + ": cannot open config file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseConfig(buffer.str(), path);
}

std::string toToml(const Config& c) {
  toml::table root{
      {"camera", toml::table{{"device", c.camera.device},
                             {"width", c.camera.width},
                             {"height", c.camera.height},
                             {"fps", c.camera.fps},
                             {"format", c.camera.format},
                             {"buffers", c.camera.buffers},
                             {"reconnect_interval_ms", c.camera.reconnectIntervalMs}}},
      {"pipeline", toml::table{{"queue_capacity", c.pipeline.queueCapacity},
                               {"pacing", c.pipeline.pacing}}},
      {"tracker", toml::table{{"landmark_model", c.tracker.landmarkModel},
                              {"redetect_interval", c.tracker.redetectInterval},
                              {"min_face_px", c.tracker.minFacePx},
                              {"detect_max_side_px", c.tracker.detectMaxSidePx}}},
      {"output", toml::table{{"recordings_dir", c.output.recordingsDir},
                             {"codec", c.output.codec}}},
  };
  std::ostringstream out;
  out << root << "\n";
  return out.str();
}

}  // namespace mimic::core
