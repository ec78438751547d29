// buildAvatarRig: an AvatarSpec to the model and driver, with what it found as notes (printed
// by the app, not by the rig) and clear errors for what cannot be done.
#include "avatar/drive/avatar_rig.h"

#include <gtest/gtest.h>

#include "drive_test_support.h"

namespace mimic::avatar {
namespace {

const std::string kShipped = std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json";

std::string joined(const std::vector<RigNote>& notes) {
  std::string s;
  for (const RigNote& n : notes) s += (n.level == RigNote::Level::kWarning ? "W " : "I ") + n.text + "\n";
  return s;
}

TEST(AvatarRig, TheDefaultHeadWithoutAPersonModelTakesTheLandmarkDrive) {
  auto rig = buildAvatarRig(AvatarSpec{}, nullptr, RigServices{{}, kShipped});
  ASSERT_TRUE(rig) << rig.error().message;
  EXPECT_EQ(rig->driver.mode(), DriveMode::kLandmarks);
  EXPECT_EQ(rig->channelNames.size(), testing::defaultHead().channels.size());
  EXPECT_EQ(rig->channelNames[0], testing::defaultHead().channels[0].name);
  EXPECT_EQ(joined(rig->notes), "I motion dynamics: " + kShipped +
                                    "\nI avatar drive: landmarks (expressions through: landmark "
                                    "vertices)\n");
}

TEST(AvatarRig, ADriveThatNeedsAPersonModelIsRefusedWithTheReason) {
  AvatarSpec spec;
  spec.drive = DriveMode::kRetarget;
  auto rig = buildAvatarRig(spec, nullptr, RigServices{{}, kShipped});
  ASSERT_FALSE(rig);
  EXPECT_EQ(rig.error().message,
            "--drive retarget needs a person model (--person) and an avatar whose expressions "
            "can be solved: no person model");
}

TEST(AvatarRig, WithAPersonModelMimicAndTheMapsFiguresAreNoted) {
  auto rig = buildAvatarRig(AvatarSpec{}, &testing::syntheticReader(), RigServices{{}, kShipped});
  ASSERT_TRUE(rig) << rig.error().message;
  EXPECT_EQ(rig->driver.mode(), DriveMode::kMimic);
  const std::string notes = joined(rig->notes);
  EXPECT_NE(notes.find("I avatar expression space: "), std::string::npos) << notes;
  EXPECT_NE(notes.find("I avatar drive: mimic (expressions through: landmark vertices)"),
            std::string::npos) << notes;
  AvatarSpec retarget;
  retarget.drive = DriveMode::kRetarget;
  auto asked = buildAvatarRig(retarget, &testing::syntheticReader(), RigServices{{}, kShipped});
  ASSERT_TRUE(asked) << asked.error().message;
  EXPECT_EQ(asked->driver.mode(), DriveMode::kRetarget);
}

TEST(AvatarRig, AnAvatarThatCannotBeReadNamesTheFile) {
  AvatarSpec spec;
  spec.path = std::string(MIMIC_TEST_TMP) + "/no_such_avatar.glb";
  auto rig = buildAvatarRig(spec, nullptr, RigServices{{}, kShipped});
  ASSERT_FALSE(rig);
  EXPECT_NE(rig.error().message.find(spec.path), std::string::npos) << rig.error().message;
}

TEST(AvatarSpec, DriveNamesParseToModes) {
  EXPECT_EQ(parseDriveMode("mimic"), DriveMode::kMimic);
  EXPECT_EQ(parseDriveMode("retarget"), DriveMode::kRetarget);
  EXPECT_EQ(parseDriveMode("landmarks"), DriveMode::kLandmarks);
  EXPECT_FALSE(parseDriveMode("Mimic").has_value());
}

}  // namespace
}  // namespace mimic::avatar
