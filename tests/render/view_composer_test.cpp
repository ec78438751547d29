// CPU composition of the view: panel placement, widget and HUD (no GL needed).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "render/panels/view_composer.h"

namespace mimic::render {
namespace {

TEST(ViewComposer, PlacesCameraAvatarWidgetAndHud) {
  ViewComposer composer({1280, 720});
  cv::Mat camera(480, 640, CV_8UC3, cv::Scalar(0, 0, 200));  // red camera
  cv::Mat avatar(720, 640, CV_8UC3, cv::Scalar(0, 200, 0));  // green avatar
  ManifoldWidgetState disk;
  disk.directions = {{0, "smile"}, {3.1416f, "frown"}};
  disk.point = {0.5f, 0};
  ViewInput in{&camera, nullptr, &avatar, &disk, {29.5, 40, "test"}, "tracking", nullptr, nullptr, {}};
  cv::Mat out;
  composer.compose(in, out);
  ASSERT_EQ(out.size(), cv::Size(1280, 720));
  EXPECT_EQ(out.at<cv::Vec3b>(360, 960), cv::Vec3b(0, 200, 0));  // avatar panel centre
  EXPECT_EQ(out.at<cv::Vec3b>(300, 320), cv::Vec3b(0, 0, 200));  // camera panel
  EXPECT_EQ(out.at<cv::Vec3b>(3, 1270), cv::Vec3b(0, 0, 0));      // HUD bar
  // The widget sits bottom-left and is not the camera colour; its live point is drawn.
  const cv::Vec3b widget = out.at<cv::Vec3b>(720 - 30, 30);
  EXPECT_NE(widget, cv::Vec3b(0, 0, 200));
  const int side = 720 / 3, cx = 8 + side / 2, cy = 720 - side - 8 + side / 2;
  const cv::Vec3b point = out.at<cv::Vec3b>(cy, cx + int(side * 0.36f * 0.5f));
  EXPECT_GT(point[2], 180);  // the yellow-orange live point
}

}  // namespace
}  // namespace mimic::render
