// FaceTracker's landmarks against hand annotation, against dlib run directly on every
// frame (detector box + shape predictor, as in dlib's face_landmark_detection_ex), and
// their frame-to-frame jitter.
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/landmarks/face_tracker.h"
#include "tracker_test_support.h"

namespace mimic::analysis {
namespace {

// Annotations and dlib-direct results, in float as read; the tracker's Shape68 is compared as
// the float pixels it holds.
using Points = std::array<cv::Point2f, kNumLandmarks>;

Points toPoints(const Shape68& shape) {
  Points p;
  for (int i = 0; i < kNumLandmarks; ++i) p[i] = toPoint2f(shape[i]);
  return p;
}

const std::string kShared = MIMIC_SHARED_DIR;
const std::string kFaces = kShared + "/faces-annotated/";

using testing::readFrames;

using testing::distance;

double meanDistance(const Points& a, const Points& b) {
  double sum = 0;
  for (int i = 0; i < kNumLandmarks; ++i) sum += distance(a[i], b[i]);
  return sum / kNumLandmarks;
}

// Outer eye corners (iBUG 36 and 45, 0-based): the 300-W "inter-ocular" normaliser.
float interOcular(const Points& p) { return distance(p[36], p[45]); }

// iBUG .pts: "version: 1", "n_points: 68", "{", 68 lines "x y", "}". The coordinates are
// 1-based (the centre of the top-left pixel is (1,1)), as menpo reads them: its PTS
// importer subtracts 1 ("we make the assumption (as is common) that PTS landmarks are
// 1-based"); returned here 0-based, like dlib's.
std::optional<Points> readPts(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.find('{') == std::string::npos) {
  }
  Points points;
  for (cv::Point2f& p : points) {
    if (!(in >> p.x >> p.y)) return std::nullopt;
    p -= cv::Point2f(1, 1);
  }
  return points;
}

// dlib run directly on a colour frame: every detection, the largest box, the predictor.
class DlibDirect {
 public:
  DlibDirect() : detector_(dlib::get_frontal_face_detector()) {
    dlib::deserialize(core::TrackerConfig{}.landmarkModel) >> predictor_;
  }
  std::optional<Points> landmarks(const cv::Mat& bgr) {
    const dlib::cv_image<dlib::bgr_pixel> image(bgr);
    const std::vector<dlib::rectangle> boxes = detector_(image);
    if (boxes.empty()) return std::nullopt;
    const auto largest = std::max_element(boxes.begin(), boxes.end(),
                                          [](auto& a, auto& b) { return a.area() < b.area(); });
    const dlib::full_object_detection shape = predictor_(image, *largest);
    Points points;
    for (int i = 0; i < kNumLandmarks; ++i) {
      points[i] = cv::Point2f(shape.part(i).x(), shape.part(i).y());
    }
    return points;
  }

 private:
  dlib::frontal_face_detector detector_;
  dlib::shape_predictor predictor_;
};

// Tracker and dlib-direct landmarks for every frame of single_face_smile, computed once.
class FaceTrackerAccuracyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto created = FaceTracker::create(core::TrackerConfig{});
    if (!created) {
      error_ = created.error().message;
      return;
    }
    tracker_ = std::move(*created);
    direct_.emplace();
    const std::vector<cv::Mat> frames = readFrames(kShared + "/recordings/single_face_smile.mp4");
    for (size_t i = 0; i < frames.size(); ++i) {
      smileTracked_.push_back(tracker_->track(frames[i], static_cast<int64_t>(i), 0));
      smileDirect_.push_back(direct_->landmarks(frames[i]));
    }
  }
  static void TearDownTestSuite() {
    tracker_.reset();
    direct_.reset();
  }
  void SetUp() override {
    ASSERT_TRUE(tracker_) << error_;
    tracker_->reset();
  }

  static std::unique_ptr<FaceTracker> tracker_;
  static std::optional<DlibDirect> direct_;
  static std::string error_;
  static std::vector<FaceObservation> smileTracked_;
  static std::vector<std::optional<Points>> smileDirect_;
};
std::unique_ptr<FaceTracker> FaceTrackerAccuracyTest::tracker_;
std::optional<DlibDirect> FaceTrackerAccuracyTest::direct_;
std::string FaceTrackerAccuracyTest::error_;
std::vector<FaceObservation> FaceTrackerAccuracyTest::smileTracked_;
std::vector<std::optional<Points>> FaceTrackerAccuracyTest::smileDirect_;

// --- Against hand annotation. ---

struct AnnotatedImage {
  std::string name;  // <name>.<ext> and <name>.pts in faces-annotated/
  std::string ext;
};

// Protocol: as in 300-W, the face region is given: each image is cropped to its annotated
// face with a margin of half the face's size each side (einstein.jpg and breakingbad.jpg
// show a second person, whom the full-frame detector would otherwise also see), and the
// tracker runs with the default config on that crop. Error (NME): mean point-to-point
// distance over the 68 points divided by the outer-eye-corner distance (300-W's
// normalisation).
//
// Thresholds: each image < 0.08, mean of the three < 0.06. dlib's model (Kazemi &
// Sullivan's ERT trained on iBUG 300-W) averages ~0.05-0.06 on 300-W-style faces, and 0.08
// is 300-W's usual "failure" bound in CED curves (some use 0.10): one image above it means
// the detection or the fit went wrong. These images may be in dlib's training data (menpo
// took them from 300-W-era sets), so this guards against broken plumbing (wrong box, wrong
// coordinates, wrong channel order), not a benchmark. Measured: takeo 0.036, einstein 0.070
// (small old photograph, 45 px inter-ocular, mouth open), breakingbad 0.045; mean 0.050.
//
// Convention: reading the .pts as 1-based (menpo's reading) gives the lower error on all
// three images (as 0-based: 0.043, 0.075, 0.046), i.e. the annotations are 1-based.
TEST_F(FaceTrackerAccuracyTest, HandAnnotatedImages) {
  double sumError = 0;
  double sumErrorZeroBased = 0;
  const std::vector<AnnotatedImage> images{
      {"takeo", "ppm"}, {"einstein", "jpg"}, {"breakingbad", "jpg"}};
  for (const AnnotatedImage& annotated : images) {
    SCOPED_TRACE(annotated.name);
    tracker_->reset();
    const cv::Mat image = cv::imread(kFaces + annotated.name + "." + annotated.ext);
    ASSERT_FALSE(image.empty());
    const std::optional<Points> truth = readPts(kFaces + annotated.name + ".pts");
    ASSERT_TRUE(truth);

    const cv::Rect2f bounds =
        cv::boundingRect(std::vector<cv::Point2f>(truth->begin(), truth->end()));
    const cv::Rect crop =
        cv::Rect(cvRound(bounds.x - bounds.width / 2), cvRound(bounds.y - bounds.height / 2),
                 cvRound(bounds.width * 2), cvRound(bounds.height * 2)) &
        cv::Rect(0, 0, image.cols, image.rows);
    const FaceObservation obs = tracker_->track(image(crop).clone(), 0, 0);
    ASSERT_EQ(obs.status, TrackStatus::kOk);
    EXPECT_EQ(obs.facesDetected, 1);

    Points found;
    Points asZeroBased = *truth;  // the annotation if the .pts were 0-based
    for (int i = 0; i < kNumLandmarks; ++i) {
      found[i] = toPoint2f(obs.landmarksPx[i]) + cv::Point2f(crop.tl());
      asZeroBased[i] += cv::Point2f(1, 1);
    }
    const double error = meanDistance(found, *truth) / interOcular(*truth);
    const double errorZeroBased = meanDistance(found, asZeroBased) / interOcular(*truth);
    std::printf(
        "[ accuracy ] %s: NME %.4f (pts read 1-based), %.4f (read 0-based), "
        "inter-ocular %.1f px\n",
        annotated.name.c_str(), error, errorZeroBased, interOcular(*truth));
    EXPECT_LT(error, 0.08);
    sumError += error;
    sumErrorZeroBased += errorZeroBased;
  }
  EXPECT_LT(sumError / images.size(), 0.06);
  EXPECT_LT(sumError, sumErrorZeroBased);
}

// --- Against dlib run directly. ---

TEST_F(FaceTrackerAccuracyTest, MatchesDlibDirectOnEveryFrame) {
  // The tracker runs the detector on frames 0, 10, 20, ... and only the predictor on a
  // carried-over box elsewhere; dlib-direct detects on every frame. Thresholds: per-frame
  // mean distance < 2 px (2% of the ~97 px inter-ocular distance), mean over the video
  // < 1 px. dlib's landmarks are integer pixels and its detector boxes jump in 20 px steps
  // on this video (HOG cells), which alone moves its landmarks by ~1 px, so ~0.5 px mean is
  // what "the same as dlib" can mean here. Measured: mean 0.73 px, worst frame 1.43 px.
  ASSERT_EQ(smileTracked_.size(), 72u);
  double sum = 0;
  double worst = 0;
  double sumInterOcular = 0;
  for (size_t i = 0; i < smileTracked_.size(); ++i) {
    ASSERT_EQ(smileTracked_[i].status, TrackStatus::kOk) << "frame " << i;
    ASSERT_TRUE(smileDirect_[i]) << "dlib finds no face in frame " << i;
    const double d = meanDistance(toPoints(smileTracked_[i].landmarksPx), *smileDirect_[i]);
    EXPECT_LT(d, 2.0) << "frame " << i;
    sum += d;
    worst = std::max(worst, d);
    sumInterOcular += interOcular(*smileDirect_[i]);
  }
  const double mean = sum / smileTracked_.size();
  const double iod = sumInterOcular / smileTracked_.size();
  std::printf(
      "[ agreement ] single_face_smile: mean %.3f px (%.4f IOD), worst frame %.3f px "
      "(%.4f IOD), IOD %.1f px\n",
      mean, mean / iod, worst, worst / iod, iod);
  EXPECT_LT(mean, 1.0);
}

TEST_F(FaceTrackerAccuracyTest, TracksTalkingFaceAndMatchesDlibDirect) {
  // franck.webm, 360x288, first 250 frames (10 s of talking, smiling, small head turns):
  // every frame tracked; every 5th frame compared with dlib-direct. Looser than on
  // single_face_smile (mean < 2 px, each < 4 px) because the face moves more. Measured:
  // mean 0.63 px, worst 1.18 px; over all 4998 frames (every 3rd compared, not run here:
  // 2 min) all tracked, mean 0.69 px, worst 1.99 px.
  const std::vector<cv::Mat> frames = readFrames(kShared + "/recordings/franck.webm", 250);
  ASSERT_EQ(frames.size(), 250u);
  double sum = 0;
  double worst = 0;
  double sumInterOcular = 0;
  int compared = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FaceObservation obs = tracker_->track(frames[i], static_cast<int64_t>(i), 0);
    ASSERT_EQ(obs.status, TrackStatus::kOk) << "frame " << i;
    if (i % 5 != 0) continue;
    const std::optional<Points> direct = direct_->landmarks(frames[i]);
    ASSERT_TRUE(direct) << "frame " << i;
    const double d = meanDistance(toPoints(obs.landmarksPx), *direct);
    EXPECT_LT(d, 4.0) << "frame " << i;
    sumInterOcular += interOcular(*direct);
    sum += d;
    worst = std::max(worst, d);
    ++compared;
  }
  std::printf(
      "[ agreement ] franck (250 frames, %d compared): mean %.3f px, worst %.3f px, "
      "IOD %.1f px\n",
      compared, sum / compared, worst, sumInterOcular / compared);
  EXPECT_LT(sum / compared, 2.0);
}

// --- Jitter. ---

// Median over frames of the mean frame-to-frame displacement of the nose bridge (27-30),
// which neither expression nor blinking moves.
double medianNoseBridgeMotion(const std::vector<Points>& track) {
  std::vector<double> motion;
  for (size_t i = 1; i < track.size(); ++i) {
    double sum = 0;
    for (int p = 27; p <= 30; ++p) sum += distance(track[i][p], track[i - 1][p]);
    motion.push_back(sum / 4);
  }
  std::nth_element(motion.begin(), motion.begin() + motion.size() / 2, motion.end());
  return motion[motion.size() / 2];
}

TEST_F(FaceTrackerAccuracyTest, NoseBridgeJitterIsSmall) {
  // The head moves slowly in this video, so frame-to-frame motion of the nose bridge is
  // mostly estimator noise. Bounds: median < 1.5% of the inter-ocular distance (~1.5 px),
  // and no more than 10% above dlib-direct's own (whose detector boxes jump). Both are
  // integer pixels; measured: tracker 0.50 px, dlib-direct 0.50 px.
  std::vector<Points> tracked;
  std::vector<Points> direct;
  double sumInterOcular = 0;
  for (size_t i = 0; i < smileTracked_.size(); ++i) {
    ASSERT_EQ(smileTracked_[i].status, TrackStatus::kOk);
    ASSERT_TRUE(smileDirect_[i]);
    tracked.push_back(toPoints(smileTracked_[i].landmarksPx));
    direct.push_back(*smileDirect_[i]);
    sumInterOcular += interOcular(*smileDirect_[i]);
  }
  const double iod = sumInterOcular / tracked.size();
  const double trackedMotion = medianNoseBridgeMotion(tracked);
  const double directMotion = medianNoseBridgeMotion(direct);
  std::printf(
      "[ jitter ] nose bridge median frame-to-frame motion: tracker %.3f px (%.4f IOD), "
      "dlib-direct %.3f px\n",
      trackedMotion, trackedMotion / iod, directMotion);
  EXPECT_LT(trackedMotion / iod, 0.015);
  EXPECT_LE(trackedMotion, directMotion * 1.1);
}

}  // namespace
}  // namespace mimic::analysis
