// End to end: `mimic replay` on real recordings, checked against dlib run directly.
#include <gtest/gtest.h>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "run_binary.h"

namespace mimic::testing {
namespace {

namespace fs = std::filesystem;
const std::string kShared = MIMIC_SHARED_DIR;
const std::string kTmp = MIMIC_TEST_TMP;

std::vector<nlohmann::json> readTrace(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

int countFrames(const std::string& path, cv::Size* size) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  cv::Mat frame;
  int n = 0;
  while (cap.read(frame)) {
    *size = frame.size();
    ++n;
  }
  return n;
}

class ReplaySmile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    result_ = runMimic("replay " + kShared + "/recordings/single_face_smile.mp4 --headless --out " +
                           kTmp + "/smile.mp4 --trace " + kTmp + "/smile.jsonl",
                       "smile");
  }
  static RunResult result_;
};
RunResult ReplaySmile::result_;

TEST_F(ReplaySmile, WritesOneTraceLinePerFrameWith68Landmarks) {
  ASSERT_EQ(result_.exitCode, 0) << result_.err;
  auto trace = readTrace(kTmp + "/smile.jsonl");
  ASSERT_EQ(trace.size(), 72u);
  int64_t lastTs = -1;
  for (size_t i = 0; i < trace.size(); ++i) {
    const auto& t = trace[i];
    EXPECT_EQ(t["seq"].get<int64_t>(), static_cast<int64_t>(i));
    EXPECT_GT(t["ts_us"].get<int64_t>(), lastTs);
    lastTs = t["ts_us"].get<int64_t>();
    EXPECT_EQ(t["status"], "ok") << "frame " << i;
    ASSERT_EQ(t["landmarks"].size(), 68u);
    EXPECT_EQ(t["landmarks"][0].size(), 2u);
    EXPECT_TRUE(t["timings_us"].contains("track"));
    EXPECT_TRUE(t["timings_us"].contains("capture"));
  }
  // 30 fps: the last frame is at 71/30 s.
  EXPECT_NEAR(lastTs - trace[0]["ts_us"].get<int64_t>(), 71 * 1e6 / 30, 2000);
  EXPECT_FALSE(fs::exists(kTmp + "/smile.jsonl.partial"));
}

TEST_F(ReplaySmile, WritesA72FrameOverlayVideo) {
  ASSERT_EQ(result_.exitCode, 0) << result_.err;
  cv::Size size;
  EXPECT_EQ(countFrames(kTmp + "/smile.mp4", &size), 72);
  EXPECT_EQ(size, cv::Size(640, 360));
  EXPECT_FALSE(fs::exists(kTmp + "/.smile.partial.mp4"));
  EXPECT_NE(result_.err.find("wrote overlay video"), std::string::npos);
}

TEST_F(ReplaySmile, LandmarksMatchDlibRunDirectlyOnEachFrame) {
  ASSERT_EQ(result_.exitCode, 0) << result_.err;
  auto trace = readTrace(kTmp + "/smile.jsonl");
  ASSERT_EQ(trace.size(), 72u);
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  dlib::deserialize(MIMIC_DLIB_MODEL) >> predictor;
  cv::VideoCapture cap(kShared + "/recordings/single_face_smile.mp4", cv::CAP_FFMPEG);
  cv::Mat frame, gray;
  double sumMean = 0, worstMean = 0;
  for (size_t i = 0; i < trace.size(); ++i) {
    ASSERT_TRUE(cap.read(frame));
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    dlib::cv_image<unsigned char> image(gray);
    auto faces = detector(image);
    ASSERT_EQ(faces.size(), 1u) << "frame " << i;
    dlib::full_object_detection shape = predictor(image, faces[0]);
    double sum = 0;
    for (int k = 0; k < 68; ++k) {
      const double dx = trace[i]["landmarks"][k][0].get<double>() - shape.part(k).x();
      const double dy = trace[i]["landmarks"][k][1].get<double>() - shape.part(k).y();
      sum += std::hypot(dx, dy);
    }
    const double mean = sum / 68;
    sumMean += mean;
    worstMean = std::max(worstMean, mean);
  }
  // dlib's own points are integers (0.5 px rounding) and tracking starts the predictor from a
  // box derived from the previous frame, not the detector's box: a few px of disagreement on
  // a ~150 px face is expected; tens of px would mean a wrong face or a broken track.
  EXPECT_LT(sumMean / trace.size(), 3.0);
  EXPECT_LT(worstMean, 6.0);
}

TEST(Replay, TruncatedVideoPlaysUpToTheBreakThenFails) {
  const std::string src = kShared + "/recordings/pexels_langer_sad_to_joy.mp4";
  const std::string cut = kTmp + "/pexels_truncated.mp4";
  {
    std::ifstream in(src, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(cut, std::ios::binary).write(bytes.data(), bytes.size() / 4);
  }
  RunResult r = runMimic("replay " + cut + " --headless --trace " + kTmp + "/cut.jsonl", "cut");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("mimic: error: " + cut + ": truncated"), std::string::npos) << r.err;
  auto trace = readTrace(kTmp + "/cut.jsonl");
  EXPECT_GT(trace.size(), 50u) << "frames before the break are processed and kept";
  EXPECT_LT(trace.size(), 472u);
}

TEST(Replay, MaxFramesStopsEarlyAndKeepsOutputs) {
  RunResult r = runMimic("replay " + kShared + "/recordings/lp_d18_mouth_laugh.mp4 --headless "
                         "--max-frames 10 --trace " + kTmp + "/ten.jsonl",
                         "ten");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readTrace(kTmp + "/ten.jsonl").size(), 10u);
}

}  // namespace
}  // namespace mimic::testing
