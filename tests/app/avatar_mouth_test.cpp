// Issue 11, "the rendered mouth visibly opens": third-party ARKit avatars driven by franck.webm
// in the mimic drive, checked on the pixels of the written video rather than on the weights.
// Another route reads the renders: dlib's own detector and 68-point shape predictor, called
// directly (not through the project's tracker), measure the inner-lip gap on the avatar panel
// of the composed view, on Franck's laughs and on his calm talk. Needs EGL (label gl).
#include <gtest/gtest.h>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "run_binary.h"

namespace mimic::testing {
namespace {

const std::string kShared = MIMIC_SHARED_DIR;

struct MouthReadings {
  std::vector<double> laugh, calm;  // inner-lip gap over the inter-ocular distance, per frame read
  int laughFrames = 0, calmFrames = 0;  // frames looked at (a frame with no face found counts)
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The inner-lip gap of a 68-point shape: the mean distance of the inner lips' upper points
// (61, 62, 63) to the lower ones facing them (67, 66, 65), over the distance between the eye
// centres (means of 36-41 and 42-47).
double innerLipGap(const dlib::full_object_detection& s) {
  auto pt = [&](int k) { return cv::Point2d(s.part(k).x(), s.part(k).y()); };
  cv::Point2d left(0, 0), right(0, 0);
  for (int k = 0; k < 6; ++k) left += pt(36 + k) / 6.0, right += pt(42 + k) / 6.0;
  const double iod = cv::norm(left - right);
  const double gap = (cv::norm(pt(61) - pt(67)) + cv::norm(pt(62) - pt(66)) + cv::norm(pt(63) - pt(65))) / 3;
  return gap / iod;
}

// Reads every third frame of the avatar panel in [60, 85) (laughing) and [140, 220) (calm).
MouthReadings readMouths(const std::string& video) {
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  dlib::deserialize(MIMIC_DLIB_MODEL) >> predictor;
  cv::VideoCapture cap(video, cv::CAP_FFMPEG);
  MouthReadings r;
  cv::Mat view, gray;
  for (int n = 0; n < 220 && cap.read(view); ++n) {
    const bool laugh = n >= 60 && n < 85, calm = n >= 140;
    if ((!laugh && !calm) || n % 3 != 0) continue;
    (laugh ? r.laughFrames : r.calmFrames)++;
    // The avatar panel: the right half of the 1280x720 composed view, below the HUD line.
    cv::cvtColor(view(cv::Rect(640, 30, 640, 690)), gray, cv::COLOR_BGR2GRAY);
    dlib::cv_image<unsigned char> image(gray);
    const std::vector<dlib::rectangle> faces = detector(image);
    if (faces.size() != 1) continue;
    (laugh ? r.laugh : r.calm).push_back(innerLipGap(predictor(image, faces[0])));
  }
  return r;
}

TEST(AvatarMouthFranck, TheRenderedMouthOfArkitAvatarsOpensOnTheLaughs) {
  // franck.webm (scripts/setup): Franck laughs around frames 40-100 (open mouth, teeth), then
  // talks calmly. The person model is the first 600 frames, as AvatarDriveFranck calibrates.
  const std::string video = std::string(MIMIC_SOURCE_DIR) + "/recordings/franck.webm";
  ASSERT_TRUE(std::filesystem::exists(video)) << video << ": run scripts/setup";
  std::string err;
  const std::string model = calibratedOnce(video + " --max-frames 600", "franck600", &err);
  ASSERT_FALSE(model.empty()) << err;
  for (const std::string avatar : {"rpm_brunette_arkit", "facecap_meshopt"}) {
    const std::string out = processTmp() + "/mouth_" + avatar + ".mp4";
    const RunResult r = runMimic("replay " + video + " --person " + model + " --headless --drive mimic --avatar " +
                                     kShared + "/avatars/" + avatar + ".glb --max-frames 220 --out " + out,
                                 "mouth_" + avatar, "XDG_CACHE_HOME=" + std::string(MIMIC_TEST_TMP) + "/xdg_cache ");
    ASSERT_EQ(r.exitCode, 0) << avatar << ":\n" << r.err;
    const MouthReadings m = readMouths(out);
    ASSERT_EQ(m.laughFrames + m.calmFrames, 36) << avatar << ": " << out << " is shorter than 220 frames";
    // dlib finds the avatar's face on nearly every frame (glasses, an untextured head and all).
    EXPECT_GE(m.laugh.size(), m.laughFrames - 1u) << avatar;
    EXPECT_GE(m.calm.size(), m.calmFrames - 2u) << avatar;
    const double laugh = median(m.laugh), calm = median(m.calm);
    std::printf("%s: inner-lip gap / IOD, laughing %.3f (%zu frames), calm %.3f (%zu frames)\n", avatar.c_str(),
                laugh, m.laugh.size(), calm, m.calm.size());
    // Visibly open: the laughing lips part by more than a tenth of the eye distance (teeth show),
    // the calm ones hardly at all.
    EXPECT_GT(laugh, 0.10) << avatar;
    EXPECT_LT(calm, 0.05) << avatar;
    EXPECT_GT(laugh, calm + 0.08) << avatar;
  }
}

}  // namespace
}  // namespace mimic::testing
