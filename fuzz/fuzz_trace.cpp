// libFuzzer target: the per-frame landmark trace reader (avatar::parseLandmarkTrack, what
// train-dynamics and calibrate read), from memory.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "avatar/learning/landmark_track.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  auto track = mimic::avatar::parseLandmarkTrack(in, "fuzz.jsonl");
  if (!track && track.error().message.empty()) __builtin_trap();
  return 0;
}
