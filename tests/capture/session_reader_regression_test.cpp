// Regression tests for SessionSource::open on hand-made hostile sessions (the inputs of
// fuzz/fuzz_session and review of its reader): each must fail with a message, never with
// undefined behaviour or a huge allocation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "capture/session_format.h"
#include "capture/session_source.h"

namespace mimic::capture {
namespace {

namespace fs = std::filesystem;

std::string makeSession(const std::string& name, const std::string& timestamps,
                        const std::string& frames) {
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/session_regression_" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  SessionInfo info;
  info.width = 8;
  info.height = 8;
  info.fps = 30;
  std::ofstream(dir + "/" + kSessionJson) << sessionJson(info);
  std::ofstream(dir + "/" + kSessionTimestamps) << timestamps;
  std::ofstream(dir + "/" + kSessionFrames, std::ios::binary) << frames;
  return dir;
}

std::string errorOpening(const std::string& dir) {
  auto s = SessionSource::open(dir, Pacing::kFast);
  return s ? std::string("(opened)") : s.error().message;
}

// Two frames of 2^62 bytes each: their end offset (2^63) overflowed int64 (undefined
// behaviour) before the frames file size was compared.
TEST(SessionReaderRegression, FrameSizesOverflowingTheEndOffsetAreRejected) {
  const std::string dir = makeSession(
      "overflow",
      "seq,capture_us,arrival_us,offset,bytes\n"
      "0,0,0,0,4611686018427387904\n"
      "1,1,1,4611686018427387904,4611686018427387904\n",
      "\xff\xd8\xff\xd9");
  EXPECT_EQ(errorOpening(dir),
            dir + "/timestamps.csv: line 3: frame of 4611686018427387904 bytes is too large");
}

}  // namespace
}  // namespace mimic::capture
