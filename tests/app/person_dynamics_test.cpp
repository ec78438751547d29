// Which motion dynamics drive the avatar (app/person_dynamics.h): an explicit file, else the
// person model's (written by calibrate), else the shipped defaults.
#include "app/person_dynamics.h"

#include <gtest/gtest.h>

#include "run_binary.h"

namespace mimic::app {
namespace {

using mimic::testing::processTmp;

TEST(ChooseDynamics, ExplicitFileThenPersonModelThenShipped) {
  auto shipped = chooseDynamics("", nullptr);
  ASSERT_TRUE(shipped) << shipped.error().message;
  EXPECT_EQ(shipped->source, shippedDynamicsPath());
  ASSERT_FALSE(shipped->params.axes.empty());

  // A person model carrying its own dynamics (here the generic ones, told apart by their axes'
  // source) is preferred to the shipped file, and an explicit file to both.
  analysis::PersonModel person;
  person.sourceVideo = "someone.mp4";
  person.motionDynamics = avatar::toJson(avatar::makeGenericDynamics()).dump();
  auto own = chooseDynamics("", &person);
  ASSERT_TRUE(own) << own.error().message;
  EXPECT_EQ(own->source, "person model (someone.mp4)");
  EXPECT_EQ(own->params.axes.front().source, "generic");
  EXPECT_NE(shipped->params.axes.front().source, "generic");

  auto explicitFile = chooseDynamics(shippedDynamicsPath(), &person);
  ASSERT_TRUE(explicitFile) << explicitFile.error().message;
  EXPECT_EQ(explicitFile->source, shippedDynamicsPath());

  // Without stored dynamics the shipped file is used.
  person.motionDynamics.clear();
  auto fallback = chooseDynamics("", &person);
  ASSERT_TRUE(fallback);
  EXPECT_EQ(fallback->source, shippedDynamicsPath());
}

TEST(ChooseDynamics, BrokenPersonDynamicsAreNamed) {
  analysis::PersonModel person;
  person.sourceVideo = "someone.mp4";
  person.motionDynamics = "{not json";
  auto r = chooseDynamics("", &person);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "person model (someone.mp4): motion dynamics are not valid JSON");
  person.motionDynamics = R"({"format":"mimic-dynamics","version":1})";
  r = chooseDynamics("", &person);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message.rfind("person model (someone.mp4) motion dynamics: ", 0), 0u)
      << r.error().message;
}

TEST(AppendObservation, KeepsLostFramesAndDropsNonIncreasingTimestamps) {
  avatar::LandmarkTrack t;
  analysis::FaceObservation o;
  o.timestampUs = 1000;
  o.status = analysis::TrackStatus::kOk;
  for (int i = 0; i < analysis::kNumLandmarks; ++i) o.landmarksPx[i] = {float(i), 2.f * i};
  appendObservation(t, o);
  o.timestampUs = 2000;
  o.status = analysis::TrackStatus::kLost;
  appendObservation(t, o);
  o.timestampUs = 2000;  // repeated: dropped
  appendObservation(t, o);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.ok, (std::vector<uint8_t>{1, 0}));
  EXPECT_EQ(t.landmarksPx[0][67], Eigen::Vector2d(67, 134));
  EXPECT_EQ(t.landmarksPx[1][67], Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace mimic::app
