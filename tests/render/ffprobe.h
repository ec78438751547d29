// What ffprobe (Debian's ffmpeg, a scripts/setup dependency) reports about a video's first
// video stream: codec, size and the number of frames it decodes.
#pragma once

#include <cstdio>
#include <map>
#include <sstream>
#include <string>

namespace mimic::testing {

struct ProbedVideo {
  std::string codec;     // ffprobe's codec_name: "h264", "mpeg4", ... ; empty if ffprobe failed
  int width = 0, height = 0;
  int frames = -1;       // frames decoded (-count_frames), not the container's claim
  std::string raw;       // ffprobe's output, for failure messages
};

inline ProbedVideo probeVideo(const std::string& path) {
  const std::string command =
      "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
      "stream=codec_name,width,height,nb_read_frames -of default=noprint_wrappers=1 '" + path +
      "' 2>&1";
  ProbedVideo v;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return v;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) v.raw += buffer;
  ::pclose(pipe);
  std::istringstream lines(v.raw);
  std::map<std::string, std::string> fields;
  for (std::string line; std::getline(lines, line);)
    if (const auto eq = line.find('='); eq != std::string::npos)
      fields[line.substr(0, eq)] = line.substr(eq + 1);
  v.codec = fields["codec_name"];
  try {
    v.width = std::stoi(fields["width"]);
    v.height = std::stoi(fields["height"]);
    v.frames = std::stoi(fields["nb_read_frames"]);
  } catch (...) {
    v.codec.clear();
  }
  return v;
}

}  // namespace mimic::testing
