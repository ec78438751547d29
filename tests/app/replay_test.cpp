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

#include "../render/ffprobe.h"
#include "run_binary.h"

namespace mimic::testing {
namespace {

namespace fs = std::filesystem;
const std::string kShared = MIMIC_SHARED_DIR;
const std::string kTmp = processTmp();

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

// Where the 640x360 source lands in the composed 1280x720 view.
cv::Rect cameraPanelRect() { return {0, 180, 640, 360}; }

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

TEST_F(ReplaySmile, WritesA72FrameComposedVideo) {
  ASSERT_EQ(result_.exitCode, 0) << result_.err;
  cv::Size size;
  EXPECT_EQ(countFrames(kTmp + "/smile.mp4", &size), 72);
  EXPECT_EQ(size, cv::Size(1280, 720)) << "the composed view, --view-size default";
  // output.codec's default "auto": H.264 where the FFmpeg backend has an encoder (libx264 on
  // Debian), every frame in the file as ffprobe decodes it.
  const ProbedVideo probed = probeVideo(kTmp + "/smile.mp4");
  EXPECT_EQ(probed.codec, "h264") << probed.raw;
  EXPECT_EQ(probed.frames, 72) << probed.raw;
  EXPECT_FALSE(fs::exists(kTmp + "/.smile.partial.mp4"));
  EXPECT_NE(result_.err.find("wrote video"), std::string::npos);
}

TEST_F(ReplaySmile, ComposedViewShowsTheCameraLeftAndTheAvatarRight) {
  ASSERT_EQ(result_.exitCode, 0) << result_.err;
  cv::VideoCapture composed(kTmp + "/smile.mp4", cv::CAP_FFMPEG);
  cv::VideoCapture source(kShared + "/recordings/single_face_smile.mp4", cv::CAP_FFMPEG);
  cv::Mat view, frame, scaled;
  for (int i = 0; i <= 40; ++i) {
    ASSERT_TRUE(composed.read(view));
    ASSERT_TRUE(source.read(frame));
  }
  // Camera panel: the 640x360 source letterboxed into the 640x720 left half (rows 180..539).
  // Away from the face (landmark mesh) and the disk inset, it is the source frame, up to the
  // lossy encoding (mean abs difference a few grey levels; a wrong placement gives >30).
  const cv::Rect strip(0, 0, 200, 280);  // top-left of the frame: door and wall
  cv::Mat a = view(cameraPanelRect())(strip), b = frame(strip);
  EXPECT_LT(cv::norm(a, b, cv::NORM_L1) / (a.total() * 3), 8.0);
  // Avatar panel: the head is drawn (skin tones, red > blue) at its centre, on the dark
  // gradient background elsewhere.
  const cv::Vec3b centre = view.at<cv::Vec3b>(330, 960);
  EXPECT_GT(centre[2], centre[0] + 40) << "skin at the avatar panel centre";
  const cv::Vec3b corner = view.at<cv::Vec3b>(700, 1270);
  EXPECT_LT(corner[2], 60) << "background at the panel corner";
}

TEST(Replay, SameSeedSameVideoAndAvatarMovesWithTheFace) {
  // Deterministic replay: the motion models run on the frames' clock with a seeded noise.
  // Lossless FFV1, so equal renders give equal decoded pixels (MPEG-4's rate control would
  // spread the HUD's differing fps text into the rest of the picture).
  const std::string video = kShared + "/recordings/single_face_smile.mp4";
  const std::string config = kTmp + "/ffv1.toml";
  std::ofstream(config) << "[output]\ncodec = \"FFV1\"\n";
  for (const char* tag : {"seed_a", "seed_b"}) {
    RunResult r = runMimic("--config " + config + " replay " + video +
                               " --headless --max-frames 45 --seed 3 --out " + kTmp + "/" + tag + ".mkv",
                           tag);
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  cv::VideoCapture a(kTmp + "/seed_a.mkv", cv::CAP_FFMPEG), b(kTmp + "/seed_b.mkv", cv::CAP_FFMPEG);
  cv::Mat fa, fb, first, last;
  int n = 0;
  while (a.read(fa)) {
    ASSERT_TRUE(b.read(fb));
    const cv::Rect avatar(640, 30, 640, 690);  // below the HUD line (its fps differs)
    EXPECT_EQ(cv::norm(fa(avatar), fb(avatar), cv::NORM_INF), 0) << "frame " << n;
    if (n == 0) first = fa(avatar).clone();
    last = fa(avatar).clone();
    ++n;
  }
  EXPECT_EQ(n, 45);
  // The person smiles during the clip: the avatar's face changes.
  EXPECT_GT(cv::norm(first, last, cv::NORM_L1) / (first.total() * 3), 1.0);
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
