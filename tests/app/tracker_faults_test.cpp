// The 2.5D AAM tracker under faults (issue 10): frames with no face, a hand-sized cover over the
// mouth, and the face returning. single_face_smile.mp4 is calibrated, then tracked with a few
// frames blanked and later the mouth covered. Checked against dlib run on the clean frames:
// no face gives status lost, the face is re-acquired within three frames of its return, and a
// fit is never reported ok while off the face (a covered mouth may be not converged, or fitted
// still on the face).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "analysis/landmarks/face_tracker.h"
#include "analysis/fitting/fit_tracker.h"
#include "analysis/fitting/tracker_evaluation.h"
#include "analysis/person_model/calibration.h"
#include "capture/video_file_source.h"

namespace mimic::analysis {
namespace {

const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";

float nme(const Shape68& a, const Shape68& b) {
  float sum = 0;
  for (int j = 0; j < kNumLandmarks; ++j) sum += static_cast<float>(cv::norm(toPoint2f(a[j]) - toPoint2f(b[j])));
  return sum / kNumLandmarks / interOcular(b);
}

TEST(TrackerFaults, NoFaceIsLostCoveredMouthNeverDriftsAndTheFaceIsReacquired) {
  auto source = capture::VideoFileSource::open(kVideo, capture::Pacing::kFast);
  ASSERT_TRUE(source) << source.error().message;
  CalibrationOptions options;
  options.progress = false;
  auto model = calibratePerson(**source, kVideo, core::TrackerConfig{}, options);
  ASSERT_TRUE(model) << model.error().message;
  auto person = std::make_shared<const PersonModel>(std::move(*model));
  auto tracker = FitTracker::create(core::TrackerConfig{}, person);
  ASSERT_TRUE(tracker) << tracker.error().message;
  auto dlib = FaceTracker::create(core::TrackerConfig{});
  ASSERT_TRUE(dlib);

  auto frames = capture::VideoFileSource::open(kVideo, capture::Pacing::kFast);
  ASSERT_TRUE(frames);
  constexpr int kBlankFrom = 20, kBlankTo = 22, kCoverFrom = 40, kCoverTo = 49;
  int returnedOk = -1, coveredNotOk = 0, afterCoverOk = -1;
  for (int i = 0;; ++i) {
    auto next = (*frames)->next();
    ASSERT_TRUE(next) << next.error().message;
    if (!next->has_value()) break;
    const cv::Mat clean = (**next).bgr;
    const FaceObservation reference = (*dlib)->track(clean, i, 0);
    ASSERT_EQ(reference.status, TrackStatus::kOk) << "frame " << i;
    cv::Mat shown = clean.clone();
    const bool blank = i >= kBlankFrom && i <= kBlankTo;
    const bool covered = i >= kCoverFrom && i <= kCoverTo;
    if (blank) shown.setTo(cv::Scalar(0, 0, 0));
    if (covered) {
      // A hand-sized block over the mouth and chin: landmarks 48-67 and 5-11, with a margin.
      std::vector<cv::Point> pts;
      for (int j : {5, 6, 7, 8, 9, 10, 11, 48, 54, 57})
        pts.push_back(toPoint2f(reference.landmarksPx[j]));
      cv::Rect box = cv::boundingRect(pts);
      box -= cv::Point(box.width / 4, box.height / 4);
      box += cv::Size(box.width / 2, box.height / 2);
      cv::rectangle(shown, box & cv::Rect(0, 0, shown.cols, shown.rows), cv::Scalar(90, 120, 170),
                    cv::FILLED);
    }
    const FaceFit fit = (*tracker)->track(shown, i, i * 33333);
    SCOPED_TRACE(::testing::Message() << "frame " << i << " status " << toString(fit.status));
    if (blank) {
      EXPECT_EQ(fit.status, FitStatus::kLost);
      continue;
    }
    if (fit.ok()) {
      // Never ok while off the face: uncovered frames agree with dlib closely, covered ones
      // (whose mouth dlib sees uncovered) stay on the face.
      EXPECT_LT(nme(fit.landmarksPx, reference.landmarksPx), covered ? 0.10f : 0.05f);
      if (i > kBlankTo && returnedOk < 0) returnedOk = i;
      if (i > kCoverTo && afterCoverOk < 0) afterCoverOk = i;
    } else if (covered) {
      ++coveredNotOk;
    }
  }
  EXPECT_GE(returnedOk, kBlankTo + 1);
  EXPECT_LE(returnedOk, kBlankTo + 3) << "re-acquired within three frames";
  EXPECT_GE(afterCoverOk, kCoverTo + 1);
  EXPECT_LE(afterCoverOk, kCoverTo + 3);
  std::printf("face back at frame %d (blank until %d); %d of %d covered frames not ok\n", returnedOk,
              kBlankTo, coveredNotOk, kCoverTo - kCoverFrom + 1);
}

}  // namespace
}  // namespace mimic::analysis
