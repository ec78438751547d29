// The motion runtime on its own (mimic_tests_avatar_motion links mimic::avatar_motion only, no
// learning code): the shipped dynamics load, summarise, drive MotionModels to a target, and their
// noise processes generate; the canonical frame puts the shipped neutral's eyes where it says.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "avatar/motion/ar_process.h"
#include "avatar/motion/dynamics_params.h"
#include "avatar/motion/motion_models.h"
#include "avatar/motion/motion_rng.h"
#include "avatar/motion/motion_signals.h"

namespace mimic::avatar {
namespace {

const std::string kDefaults = std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json";

TEST(MotionRuntimeAlone, ShippedDynamicsDriveTheModelsToTheTarget) {
  auto params = loadDynamics(kDefaults);
  ASSERT_TRUE(params) << params.error().message;
  MotionOptions o;
  o.noise = false;
  auto models = MotionModels::create(*params, 7, o);
  ASSERT_TRUE(models) << models.error().message;
  const std::vector<double> targets(models->axisCount(), 0.05);
  for (int i = 0; i < 300; ++i) models->step(targets, 1.0 / 60.0);  // 5 s
  for (double d : models->displacements()) EXPECT_NEAR(d, 0.05, 0.005);
}

TEST(MotionRuntimeAlone, ShippedDynamicsSummariseAndGenerateNoise) {
  auto summary = summarizeDynamicsFile(kDefaults);
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_FALSE(summary->empty());
  auto params = loadDynamics(kDefaults);
  ASSERT_TRUE(params) << params.error().message;
  ASSERT_FALSE(params->clusters.empty());
  MotionRng rng(3);
  const std::vector<double> n = generateAr(params->clusters[0].ar, 200, rng);
  ASSERT_EQ(n.size(), 200u);
  for (double v : n) EXPECT_TRUE(std::isfinite(v));
}

TEST(MotionRuntimeAlone, CanonicalFrameOfTheShippedNeutralIsTheIdentity) {
  auto params = loadDynamics(kDefaults);
  ASSERT_TRUE(params) << params.error().message;
  const Similarity s = canonicalFrame(params->neutral);
  EXPECT_NEAR((s.sR - Eigen::Matrix2d::Identity()).norm(), 0.0, 1e-3);
  EXPECT_NEAR(s.t.norm(), 0.0, 1e-3);
}

}  // namespace
}  // namespace mimic::avatar
