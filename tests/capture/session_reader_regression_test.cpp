// Regression tests for SessionSource::open on hand-made hostile sessions (the inputs of
// fuzz/fuzz_session and review of its reader): each must fail with a message, never with
// undefined behaviour or a huge allocation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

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

// An 8x8 JPEG whose frame header says 60000x60000: cv::imdecode threw cv::Exception (over its
// 2^30-pixel limit) out of SessionSource::next, terminating the replay (found by trying the
// allocation limit of fuzz/fuzz_session by hand); smaller lies made OpenCV allocate gigabytes.
TEST(SessionReaderRegression, JpegDeclaringAHugeFrameIsReportedNotDecoded) {
  std::vector<uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", cv::Mat(8, 8, CV_8UC3, cv::Scalar(10, 20, 30)), jpeg));
  size_t sof = 2;
  while (sof + 1 < jpeg.size() && !(jpeg[sof] == 0xFF && jpeg[sof + 1] == 0xC0)) ++sof;
  ASSERT_LT(sof + 9, jpeg.size()) << "no baseline frame header";
  ASSERT_EQ((jpeg[sof + 5] << 8) | jpeg[sof + 6], 8) << "height as encoded";
  for (size_t at : {sof + 5, sof + 7}) {  // height, width: 60000 = 0xEA60
    jpeg[at] = 0xEA;
    jpeg[at + 1] = 0x60;
  }
  const std::string bytes(jpeg.begin(), jpeg.end());
  const std::string dir = makeSession(
      "huge_jpeg", "seq,capture_us,arrival_us,offset,bytes\n0,0,0,0," + std::to_string(bytes.size()) + "\n",
      bytes);
  auto session = SessionSource::open(dir, Pacing::kFast);
  ASSERT_TRUE(session.has_value()) << session.error().message;
  auto frame = (*session)->next();
  ASSERT_FALSE(frame.has_value());
  EXPECT_EQ(frame.error().message,
            dir + "/frames.mjpeg: frame 0 (seq 0, bytes 0.." + std::to_string(bytes.size()) +
                ") is a 60000x60000 JPEG, larger than 8192x8192");
}

}  // namespace
}  // namespace mimic::capture
