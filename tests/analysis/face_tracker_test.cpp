// FaceTracker behaviour: model errors, losing and finding faces, choosing among several
// faces, the detector's cadence, and the mapping of boxes through resampled detections.
// (Agreement with dlib run directly, accuracy and jitter: face_tracker_accuracy_test.cpp.)
#include "analysis/landmarks/face_tracker.h"
#include "tracker_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

namespace mimic::analysis {
namespace {

const std::string kShared = MIMIC_SHARED_DIR;
const std::string kFaces = kShared + "/faces-annotated/";
const std::string kSmileVideo = kShared + "/recordings/single_face_smile.mp4";

std::string tmpDir() {
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/analysis";
  std::filesystem::create_directories(dir);
  return dir;
}

using testing::readFrames;

cv::Point2f centreOf(const cv::Rect2f& box) {
  return {box.x + (box.width - 1) / 2, box.y + (box.height - 1) / 2};
}

using testing::distance;

// A pixel-centre coordinate x in an image upscaled by 2 is at 2x + 0.5.
cv::Point2f upscaled2(cv::Point2f p) { return 2.0f * p + cv::Point2f(0.5f, 0.5f); }

// One tracker for the whole file: loading the 95 MB model takes about a second.
class FaceTrackerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto created = FaceTracker::create(core::TrackerConfig{});
    if (created) {
      tracker_ = std::move(*created);
    } else {
      error_ = created.error().message;
    }
  }
  static void TearDownTestSuite() { tracker_.reset(); }
  void SetUp() override {
    ASSERT_TRUE(tracker_) << error_;
    tracker_->reset();
  }
  static FaceTracker& tracker() { return *tracker_; }

  static std::unique_ptr<FaceTracker> tracker_;
  static std::string error_;
};
std::unique_ptr<FaceTracker> FaceTrackerTest::tracker_;
std::string FaceTrackerTest::error_;

// --- Model errors: exact texts. ---

TEST(FaceTrackerCreate, MissingModelNamesPathAndPackage) {
  core::TrackerConfig config;
  config.landmarkModel = tmpDir() + "/no_such_model.dat";
  const auto created = FaceTracker::create(config);
  ASSERT_FALSE(created);
  EXPECT_EQ(
      created.error().message,
      config.landmarkModel + ": landmark model not found (install Debian package libdlib-data)");
}

TEST(FaceTrackerCreate, TruncatedModelIsReported) {
  core::TrackerConfig config;
  config.landmarkModel = tmpDir() + "/truncated_model.dat";
  {
    std::ifstream in(core::TrackerConfig{}.landmarkModel, std::ios::binary);
    ASSERT_TRUE(in) << "dlib model missing";
    std::vector<char> head(1'000'000);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(config.landmarkModel, std::ios::binary).write(head.data(), in.gcount());
  }
  const auto created = FaceTracker::create(config);
  ASSERT_FALSE(created);
  EXPECT_EQ(created.error().message, config.landmarkModel +
                                         ": cannot read landmark model: file is truncated "
                                         "(ends after 1000000 bytes)");
}

TEST(FaceTrackerCreate, EmptyModelIsTruncated) {
  core::TrackerConfig config;
  config.landmarkModel = tmpDir() + "/empty_model.dat";
  std::ofstream(config.landmarkModel, std::ios::binary).flush();
  const auto created = FaceTracker::create(config);
  ASSERT_FALSE(created);
  EXPECT_EQ(created.error().message,
            config.landmarkModel +
                ": cannot read landmark model: file is truncated (ends after 0 bytes)");
}

TEST(FaceTrackerCreate, CorruptModelIsReported) {
  core::TrackerConfig config;
  config.landmarkModel = tmpDir() + "/corrupt_model.dat";
  std::ofstream(config.landmarkModel, std::ios::binary) << "this is not a model, just some text\n";
  const auto created = FaceTracker::create(config);
  ASSERT_FALSE(created);
  EXPECT_EQ(created.error().message,
            config.landmarkModel +
                ": cannot read landmark model: not a dlib shape predictor "
                "(Unexpected version found while deserializing dlib::shape_predictor.)");
}

TEST(FaceTrackerCreate, DirectoryIsNotAModel) {
  core::TrackerConfig config;
  config.landmarkModel = tmpDir();
  const auto created = FaceTracker::create(config);
  ASSERT_FALSE(created);
  EXPECT_EQ(created.error().message, tmpDir() + ": cannot read landmark model: is a directory");
}

// --- No face. ---

TEST_F(FaceTrackerTest, NoFaceIsLostThenFaceIsFound) {
  const cv::Mat blank(360, 640, CV_8UC3, cv::Scalar::all(0));
  cv::Mat noise(360, 640, CV_8UC3);
  cv::theRNG().state = 12345;
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(256));

  for (const cv::Mat* image : std::vector<const cv::Mat*>{&blank, &noise, &blank}) {
    const FaceObservation obs = tracker().track(*image, 7, 700);
    EXPECT_EQ(obs.status, TrackStatus::kLost);
    EXPECT_TRUE(obs.detectorRan);
    EXPECT_EQ(obs.facesDetected, 0);
    EXPECT_EQ(obs.seq, 7);
    EXPECT_EQ(obs.timestampUs, 700);
    EXPECT_FALSE(tracker().isTracking());
  }

  const std::vector<cv::Mat> frames = readFrames(kSmileVideo, 1);
  ASSERT_EQ(frames.size(), 1u);
  const FaceObservation found = tracker().track(frames[0], 8, 800);
  EXPECT_EQ(found.status, TrackStatus::kOk);
  EXPECT_TRUE(found.detectorRan);
  EXPECT_EQ(found.facesDetected, 1);
  EXPECT_TRUE(tracker().isTracking());

  // The face vanishes: the carried-over track must be dropped by the next validation, i.e.
  // within redetectInterval frames, and stay dropped.
  const int interval = core::TrackerConfig{}.redetectInterval;
  int lostAt = -1;
  for (int i = 1; i <= interval + 3; ++i) {
    const FaceObservation obs = tracker().track(blank, 8 + i, 0);
    if (obs.status == TrackStatus::kLost && lostAt < 0) lostAt = i;
    if (lostAt >= 0) {
      EXPECT_EQ(obs.status, TrackStatus::kLost) << "frame " << i;
    }
  }
  EXPECT_GE(lostAt, 1);
  EXPECT_LE(lostAt, interval);
}

// --- Detector cadence on a calm single-face video. ---

TEST_F(FaceTrackerTest, DetectorRunsOnlyEveryRedetectInterval) {
  const std::vector<cv::Mat> frames = readFrames(kSmileVideo);
  ASSERT_EQ(frames.size(), 72u);
  const int interval = core::TrackerConfig{}.redetectInterval;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FaceObservation obs = tracker().track(frames[i], static_cast<int64_t>(i), 0);
    ASSERT_EQ(obs.status, TrackStatus::kOk) << "frame " << i;
    EXPECT_EQ(obs.detectorRan, i % interval == 0) << "frame " << i;
    EXPECT_EQ(obs.facesDetected, obs.detectorRan ? 1 : 0) << "frame " << i;
  }
}

// --- Sudden changes: the carried-over box fails its sanity check, the detector decides. ---

cv::Mat shifted(const cv::Mat& image, float dx) {
  cv::Mat out;
  const cv::Matx23f move(1, 0, dx, 0, 1, 0);
  cv::warpAffine(image, out, move, image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

TEST_F(FaceTrackerTest, FaceLeavingTheFrameIsLost) {
  // The face (detector box x 194..393 of 640) slides right 25 px per frame. While it is
  // fully in view it is tracked; a box more than half outside the image is never reported;
  // once the face is out of view the track is lost.
  const std::vector<cv::Mat> frames = readFrames(kSmileVideo, 1);
  ASSERT_EQ(frames.size(), 1u);
  bool lost = false;
  for (int i = 0; i * 25 < 640; ++i) {
    const float dx = 25.0f * i;
    const FaceObservation obs = tracker().track(shifted(frames[0], dx), i, 0);
    const float right = 393 + dx;
    if (right < 640) {
      EXPECT_EQ(obs.status, TrackStatus::kOk) << "shift " << dx;
    }
    if (obs.status == TrackStatus::kOk) {
      const cv::Rect2f& box = obs.faceBoxPx;
      const float inside = std::max(0.0f, std::min(box.x + box.width, 640.0f) - box.x) / box.width;
      EXPECT_GE(inside, 0.5f) << "shift " << dx;
    }
    if (194 + dx >= 640) {
      EXPECT_EQ(obs.status, TrackStatus::kLost) << "shift " << dx;
    }
    lost = lost || obs.status == TrackStatus::kLost;
  }
  EXPECT_TRUE(lost);
}

TEST_F(FaceTrackerTest, FollowsSuddenZoom) {
  // The camera zooms 1.6x about the face between two frames: within two frames the box
  // has the zoomed face's size (the detector's box on the zoomed frame) to within 10%.
  const std::vector<cv::Mat> frames = readFrames(kSmileVideo, 1);
  ASSERT_EQ(frames.size(), 1u);
  const FaceObservation before = tracker().track(frames[0], 0, 0);
  ASSERT_EQ(before.status, TrackStatus::kOk);
  const cv::Point2f centre = centreOf(before.faceBoxPx);
  const cv::Mat zoom = cv::getRotationMatrix2D(centre, 0, 1.6);
  cv::Mat zoomed;
  cv::warpAffine(frames[0], zoomed, zoom, frames[0].size(), cv::INTER_LINEAR);

  tracker().track(zoomed, 1, 0);
  const FaceObservation after = tracker().track(zoomed, 2, 0);
  ASSERT_EQ(after.status, TrackStatus::kOk);
  tracker().reset();
  const FaceObservation detected = tracker().track(zoomed, 0, 0);
  ASSERT_EQ(detected.status, TrackStatus::kOk);
  std::printf("[ zoom ] box %.0f px before, %.0f px two frames after, %.0f px detected\n",
              before.faceBoxPx.width, after.faceBoxPx.width, detected.faceBoxPx.width);
  EXPECT_NEAR(after.faceBoxPx.width, detected.faceBoxPx.width, 0.1f * detected.faceBoxPx.width);
}

// --- Resampled detection maps boxes back to frame pixels. ---

TEST_F(FaceTrackerTest, DownscaledDetectionMatchesNativeDetection) {
  // A 1280x720 frame is detected at 640x360 (detectMaxSidePx) and its box scaled back; the
  // landmarks must land where they do on the native 640x360 frame, scaled by 2. Tolerance:
  // the detector's boxes are quantised (8 px HOG cells at the detection scale, i.e. 16 px
  // here), which moves dlib's landmarks by ~1-2 px at 640x360, so 3 px at 1280x720.
  const std::vector<cv::Mat> frames = readFrames(kSmileVideo, 1);
  ASSERT_EQ(frames.size(), 1u);
  const FaceObservation native = tracker().track(frames[0], 0, 0);
  ASSERT_EQ(native.status, TrackStatus::kOk);
  cv::Mat large;
  cv::resize(frames[0], large, cv::Size(1280, 720), 0, 0, cv::INTER_LINEAR);
  tracker().reset();
  const FaceObservation scaled = tracker().track(large, 0, 0);
  ASSERT_EQ(scaled.status, TrackStatus::kOk);
  double sum = 0;
  for (int i = 0; i < kNumLandmarks; ++i) {
    sum += distance(toPoint2f(scaled.landmarksPx[i]), upscaled2(toPoint2f(native.landmarksPx[i])));
  }
  EXPECT_LT(sum / kNumLandmarks, 3.0);
  EXPECT_NEAR(scaled.faceBoxPx.width, 2 * native.faceBoxPx.width,
              0.15 * 2 * native.faceBoxPx.width);
  EXPECT_LT(distance(centreOf(scaled.faceBoxPx), upscaled2(centreOf(native.faceBoxPx))),
            0.1f * scaled.faceBoxPx.width);
}

TEST_F(FaceTrackerTest, SmallFrameIsUpsampledWhenNoFaceFound) {
  // takeo at half size (75x112): the face box is ~50 px, below the detector's 80 px window,
  // so only the upsampled retry can find it.
  cv::Mat takeo = cv::imread(kFaces + "takeo.ppm");
  ASSERT_FALSE(takeo.empty());
  cv::Mat small;
  cv::resize(takeo, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  const FaceObservation obs = tracker().track(small, 0, 0);
  ASSERT_EQ(obs.status, TrackStatus::kOk);
  EXPECT_EQ(obs.facesDetected, 1);
  EXPECT_GE(obs.faceBoxPx.width, 40.0f);
  EXPECT_LT(obs.faceBoxPx.width, 70.0f);
}

// --- Several faces. ---

struct MultiFaceScene {
  std::string file;
  int faces;                     // faces dlib finds at native scale
  cv::Point2f centreA;           // the face to track (dlib box centre, measured)
  float sideA;                   // its dlib box side
  cv::Point2f centreLargest;     // the largest face (unique), or (-1,-1) if sizes tie
  std::vector<cv::Rect> masksA;  // cover every face but A
};

// Boxes from dlib's detector at native scale: 2009_004587: man (150,45) 88 px, woman
// (261,277) 73 px. 2008_002506: left (123,54) 105 px, right (330,77) 105 px, middle
// (227,102) 88 px.
const MultiFaceScene kTwoFaces{
    "2009_004587.jpg", 2, {297, 313}, 73, {193.5f, 88.5f}, {cv::Rect(130, 20, 130, 135)}};
const MultiFaceScene kThreeFaces{
    "2008_002506.jpg", 3,
    {270.5f, 145.5f},  88,
    {-1, -1},          {cv::Rect(105, 35, 121, 135), cv::Rect(328, 55, 125, 145)}};

void expectOnFace(const FaceObservation& obs, cv::Point2f centre, float side, int frame) {
  ASSERT_EQ(obs.status, TrackStatus::kOk) << "frame " << frame;
  EXPECT_LT(distance(centreOf(obs.faceBoxPx), centre), 0.3f * side)
      << "frame " << frame << ": box at " << centreOf(obs.faceBoxPx);
}

class MultiFaceTest : public FaceTrackerTest,
                      public ::testing::WithParamInterface<MultiFaceScene> {};

TEST_P(MultiFaceTest, KeepsTrackedFaceWhenOthersAppear) {
  const MultiFaceScene& scene = GetParam();
  const cv::Mat full = cv::imread(kFaces + scene.file);
  ASSERT_FALSE(full.empty());
  cv::Mat onlyA = full.clone();
  for (const cv::Rect& mask : scene.masksA) onlyA(mask).setTo(cv::Scalar::all(128));

  // Only A in view: the track starts on A.
  int frame = 0;
  for (; frame < 3; ++frame) {
    const FaceObservation obs = tracker().track(onlyA, frame, 0);
    expectOnFace(obs, scene.centreA, scene.sideA, frame);
    if (frame == 0) {
      EXPECT_EQ(obs.facesDetected, 1);
    }
  }
  // All faces in view, through two validations: still A.
  const int interval = core::TrackerConfig{}.redetectInterval;
  int validations = 0;
  for (; frame < 3 + 2 * interval; ++frame) {
    const FaceObservation obs = tracker().track(full, frame, 0);
    expectOnFace(obs, scene.centreA, scene.sideA, frame);
    validations += obs.detectorRan ? 1 : 0;
  }
  EXPECT_EQ(validations, 2);

  // The face is lost (blank frames), then all faces reappear: the full-frame detection
  // takes the face nearest to where A was last seen, not the largest.
  const cv::Mat blank(full.size(), CV_8UC3, cv::Scalar::all(0));
  for (int i = 0; i <= interval && tracker().isTracking(); ++i) tracker().track(blank, frame++, 0);
  ASSERT_FALSE(tracker().isTracking());
  const FaceObservation back = tracker().track(full, frame++, 0);
  EXPECT_TRUE(back.detectorRan);
  EXPECT_EQ(back.facesDetected, scene.faces);
  expectOnFace(back, scene.centreA, scene.sideA, frame);
}

TEST_P(MultiFaceTest, WithoutHistoryTakesLargestFace) {
  const MultiFaceScene& scene = GetParam();
  const cv::Mat full = cv::imread(kFaces + scene.file);
  ASSERT_FALSE(full.empty());
  cv::Mat onlyA = full.clone();
  for (const cv::Rect& mask : scene.masksA) onlyA(mask).setTo(cv::Scalar::all(128));
  expectOnFace(tracker().track(onlyA, 0, 0), scene.centreA, scene.sideA, 0);

  tracker().reset();
  const FaceObservation obs = tracker().track(full, 1, 0);
  ASSERT_EQ(obs.status, TrackStatus::kOk);
  EXPECT_EQ(obs.facesDetected, scene.faces);
  if (scene.centreLargest.x >= 0) {
    expectOnFace(obs, scene.centreLargest, obs.faceBoxPx.width, 1);
  } else {  // a tie between the largest: any of them, but not A
    EXPECT_GT(distance(centreOf(obs.faceBoxPx), scene.centreA), scene.sideA);
    EXPECT_GT(obs.faceBoxPx.width, scene.sideA * 1.1f);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, MultiFaceTest, ::testing::Values(kTwoFaces, kThreeFaces),
                         [](const auto& info) {
                           return "faces" + std::to_string(info.param.faces);
                         });

}  // namespace
}  // namespace mimic::analysis
