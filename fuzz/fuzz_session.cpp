// libFuzzer target: a recorded session folder (capture::SessionSource: session.json through
// parseSessionJson, timestamps.csv through core::readCompleteLines, frames.mjpeg), then reads
// its frames. The input holds the three files separated by a line "--mimic-fuzz--".
#include <cstddef>
#include <cstdint>
#include <string>

#include "capture/session_format.h"
#include "capture/session_source.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mimic;
  auto parts = fuzz::splitInput(data, size, "\n--mimic-fuzz--\n", 3);
  parts.resize(3);
  fuzz::writeScratchFile(capture::kSessionJson, parts[0]);
  fuzz::writeScratchFile(capture::kSessionTimestamps, parts[1]);
  fuzz::writeScratchFile(capture::kSessionFrames, parts[2]);
  auto source = capture::SessionSource::open(fuzz::scratchDir(), capture::Pacing::kFast);
  if (!source) {
    if (source.error().message.empty()) __builtin_trap();
    return 0;
  }
  for (int i = 0; i < 64; ++i) {  // a frame decodes or fails with a message; never crashes
    auto frame = (*source)->next();
    if (!frame) {
      if (frame.error().message.empty()) __builtin_trap();
      break;
    }
    if (!*frame) break;
  }
  return 0;
}
