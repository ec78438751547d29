// Shared helpers of the render tests: a GL context fixture (EGL without a display, so it fails
// rather than skips when no context can be made: the GL tests must run everywhere),
// the default avatar's path and golden-image comparison.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "avatar/model/avatar_model.h"
#include "render/gl/gl_context.h"

namespace mimic::render::testing {

// Weights indexed like m.channels: the named channels set, every other one 0 (a name the
// model lacks fails the test).
inline std::vector<float> weightsFor(const avatar::AvatarModel& m,
                                     std::initializer_list<std::pair<const char*, float>> w) {
  std::vector<float> out(m.channels.size(), 0.0f);
  for (auto [name, value] : w) {
    auto c = m.findChannel(name);
    EXPECT_TRUE(c) << name;
    if (c) out[*c] = value;
  }
  return out;
}

inline std::string defaultAvatarPath() {
  return std::string(MIMIC_TEST_TMP) + "/../assets/default_head.glb";
}
inline std::string goldenPath(const std::string& name) {
  return std::string(MIMIC_SOURCE_DIR) + "/tests/golden/" + name + ".png";
}
inline bool updatingGoldens() {
  const char* v = std::getenv("MIMIC_UPDATE_GOLDENS");
  return v && std::string(v) == "1";
}

class GlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = GlContext::createHidden();
    ASSERT_TRUE(context) << "no OpenGL context: " << context.error().message;
    context_ = std::move(*context);
  }
  void TearDown() override { context_.reset(); }
  std::unique_ptr<GlContext> context_;
};

struct ImageDiff {
  double maxDiff = 0;   // largest per-channel difference, 0..255
  double meanDiff = 0;  // mean per-channel difference over the image, 0..255
};

inline ImageDiff diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  double maxV = 0;
  cv::minMaxLoc(d.reshape(1), nullptr, &maxV);
  const cv::Scalar m = cv::mean(d);
  return {maxV, (m[0] + m[1] + m[2]) / 3};
}

// Compares with tests/golden/<name>.png; with MIMIC_UPDATE_GOLDENS=1 (scripts/update-goldens)
// writes the golden instead.
inline void expectMatchesGolden(const cv::Mat& image, const std::string& name, double maxDiff,
                                double meanDiff) {
  const std::string path = goldenPath(name);
  if (updatingGoldens()) {
    ASSERT_TRUE(cv::imwrite(path, image)) << path;
    return;
  }
  cv::Mat golden = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(golden.empty()) << path << " is missing: run scripts/update-goldens";
  ASSERT_EQ(golden.size(), image.size()) << path;
  const ImageDiff d = diff(image, golden);
  if (d.maxDiff > maxDiff || d.meanDiff > meanDiff)
    cv::imwrite(std::string(MIMIC_TEST_TMP) + "/" + name + ".actual.png", image);
  EXPECT_LE(d.maxDiff, maxDiff) << name << " (actual image in test-tmp/)";
  EXPECT_LE(d.meanDiff, meanDiff) << name << " (actual image in test-tmp/)";
}

}  // namespace mimic::render::testing
