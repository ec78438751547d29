// `mimic replay --headless --out` on a machine without a display (what scripts/demo runs there):
// the written video's avatar panel shows the avatar, rendered through EGL, not the background.
// The reference is the same replay with the offscreen context refused (MIMIC_GL=none), whose
// panel is the plain background with its "no avatar" note.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "../app/run_binary.h"

namespace mimic::testing {
namespace {

const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
// No X server and no Wayland for the child, whatever this test runs under.
const std::string kNoDisplay = "env -u DISPLAY -u WAYLAND_DISPLAY ";
constexpr int kFrames = 24;
constexpr int kInspected = 20;
// The avatar panel is the right half of the 1280x720 view (ViewComposer::avatarRect); the head
// is drawn around its centre. This box keeps clear of the panel's edges and the disk inset.
const cv::Rect kHeadBox(800, 140, 320, 380);

cv::Mat frameOf(const std::string& path, int index) {
  cv::VideoCapture video(path, cv::CAP_FFMPEG);
  cv::Mat frame;
  for (int i = 0; i <= index; ++i)
    if (!video.read(frame)) return {};
  return frame;
}

// Fraction of the pixels of `bgr` that look like the head's skin (red well above blue); the
// background is a dark blue-grey gradient.
double skinFraction(const cv::Mat& bgr) {
  int skin = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (p[2] > p[0] + 40 && p[2] > 80) ++skin;
    }
  return static_cast<double>(skin) / bgr.total();
}

TEST(HeadlessReplay, AvatarPanelShowsTheAvatarWithoutADisplay) {
  const std::string out = processTmp() + "/headless_avatar.mkv";
  const std::string reference = processTmp() + "/headless_no_avatar.mkv";
  const std::string args = "replay " + kVideo + " --headless --max-frames " +
                           std::to_string(kFrames) + " --out ";
  RunResult avatar = runMimic(args + out, "headless_avatar", kNoDisplay + "-u MIMIC_GL ");
  ASSERT_EQ(avatar.exitCode, 0) << avatar.err;
  // Warnings go to standard output (spdlog), the summary to standard error.
  EXPECT_EQ(avatar.out.find("avatar panel disabled"), std::string::npos) << avatar.out;
  RunResult none = runMimic(args + reference, "headless_no_avatar", kNoDisplay + "MIMIC_GL=none ");
  ASSERT_EQ(none.exitCode, 0) << none.err;
  ASSERT_NE(none.out.find("avatar panel disabled"), std::string::npos)
      << "the reference must have no avatar: " << none.out;

  const cv::Mat withAvatar = frameOf(out, kInspected);
  const cv::Mat background = frameOf(reference, kInspected);
  ASSERT_FALSE(withAvatar.empty()) << out;
  ASSERT_FALSE(background.empty()) << reference;
  ASSERT_EQ(withAvatar.size(), cv::Size(1280, 720));
  const cv::Mat head = withAvatar(kHeadBox), plain = background(kHeadBox);

  // The camera half is the same in both (the avatar is only drawn on the right).
  const cv::Rect cameraHalf(0, 0, 640, 720);
  EXPECT_LT(cv::norm(withAvatar(cameraHalf), background(cameraHalf), cv::NORM_L1) /
                (cameraHalf.area() * 3.0), 2.0);
  // The head box: mostly skin with the avatar, none on the background.
  EXPECT_GT(skinFraction(head), 0.25);
  EXPECT_LT(skinFraction(plain), 0.01);
  // And far from the background in plain pixel statistics: mean difference and spread.
  cv::Mat difference;
  cv::absdiff(head, plain, difference);
  const cv::Scalar meanDiff = cv::mean(difference);
  EXPECT_GT((meanDiff[0] + meanDiff[1] + meanDiff[2]) / 3, 25.0);
  cv::Scalar mean, spread, plainMean, plainSpread;
  cv::meanStdDev(head, mean, spread);
  cv::meanStdDev(plain, plainMean, plainSpread);
  EXPECT_GT(spread[2], plainSpread[2] + 10) << "shading and features, not a flat background";
}

}  // namespace
}  // namespace mimic::testing
