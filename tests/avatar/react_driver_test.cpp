// AvatarDriver with a reactor (--react), on the synthetic person model: a joyful face answered by
// a rule's target. Ground truth by another route: a driver without a reactor, dragged to the
// target point (observeDisk), is where the reacting driver must arrive; the reaction is named in
// the pose; the head still follows the face; the other drives ignore the reactor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "avatar/drive/avatar_driver.h"
#include "avatar/drive/reactor.h"
#include "drive_test_support.h"

namespace mimic::avatar {
namespace {

using testing::defaultHead;
using testing::shippedDynamics;
using testing::smileOf;

TEST(ReactingDriver, AnswersAJoyfulFaceWithTheRulesTargetThroughTheMotionModels) {
  const analysis::ExpressionReader& reader = testing::syntheticReader();
  auto rules = parseReactRules(R"(
[[rule]]
name = "frown back"
label = "joy"
held = 0.2
delay = 0.2
target = [0.0, 0.0]
)", "t.toml");
  ASSERT_TRUE(rules) << rules.error().message;
  auto reactor = Reactor::create(*rules, reader);
  ASSERT_TRUE(reactor) << reactor.error().message;

  auto reacting = AvatarDriver::create(defaultHead(), shippedDynamics(), 5, &reader);
  auto plain = AvatarDriver::create(defaultHead(), shippedDynamics(), 5, &reader);
  ASSERT_TRUE(reacting && plain);
  EXPECT_FALSE(reacting->pose().react);
  reacting->setReactor(std::move(*reactor));
  EXPECT_TRUE(reacting->pose().react);
  reacting->setNoise(false);
  plain->setNoise(false);

  analysis::FaceFit face;
  face.status = analysis::FitStatus::kOk;
  const analysis::ExpressionReading r = testing::joyReading();
  ASSERT_TRUE(r.valid);
  // Joy for 0.4 s (held + delay): the reacting driver mirrors it, as the plain one does.
  int64_t now = 0;
  for (; now < 400000; now += 40000) {
    face.timestampUs = now;
    reacting->observe(face, r);
    plain->observe(face, r);
    EXPECT_TRUE(reacting->stepTo(now).reaction.empty()) << now;
    plain->stepTo(now);
  }
  const float mirrored = smileOf(reacting->weights());
  EXPECT_NEAR(mirrored, smileOf(plain->weights()), 1e-5f);
  EXPECT_GT(mirrored, 0.1f);
  // Then the rule reacts: the target (the neutral here) instead of the smile, reached gradually.
  float last = mirrored;
  int falling = 0;
  for (; now < 3000000; now += 40000) {
    face.timestampUs = now;
    face.headPose.yawDeg = now >= 2000000 ? 20.0f : 0.0f;  // the head turns for the last second
    reacting->observe(face, r);
    plain->observeDisk({0, 0});
    plain->observe(face, {});  // the head only: a face without a reading keeps the target
    const AvatarPose& p = reacting->stepTo(now);
    plain->stepTo(now);
    EXPECT_EQ(p.reaction, "frown back") << now;
    falling += smileOf(p.weights) < last - 1e-4f;
    last = smileOf(p.weights);
  }
  EXPECT_GE(falling, 3) << "the smile fades over several frames";
  EXPECT_LT(smileOf(reacting->weights()), 0.2f * mirrored);
  for (size_t k = 0; k < reacting->weights().size(); ++k)
    EXPECT_NEAR(reacting->weights()[k], plain->weights()[k], 0.02f) << defaultHead().channels[k].name;
  EXPECT_GT(reacting->head().yawDeg, 10.0f) << "the head keeps following the face";
  EXPECT_NEAR(reacting->head().yawDeg, plain->head().yawDeg, 1e-4f);
  // The retarget drive ignores the reactor.
  reacting->setMode(DriveMode::kRetarget);
  reacting->observe(face, r);
  EXPECT_TRUE(reacting->stepTo(now).reaction.empty());
}

}  // namespace
}  // namespace mimic::avatar
