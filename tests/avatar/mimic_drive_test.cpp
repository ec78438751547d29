// The mimic drive (thesis 4.3 + ch. 5): the reading's disk point -> CMa -> the avatar pose there
// -> motion-model targets -> weights solved from the animated markers. Ground truth by another
// route: the pose CMa gives at the point (RetargetMap::atDisk, called directly) is where the drive
// must arrive, through the dynamics; on the synthetic person model of the app tests.
#include "avatar/drive/mimic_drive.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "drive_test_support.h"

namespace mimic::avatar {
namespace {

using testing::smileOf;

class MimicDriveTest : public ::testing::Test {
 protected:
  MimicDriveTest()
      : solver_(testing::defaultHeadSolver()),
        motion_(testing::shippedMarkerMotion(3)),
        weights_(testing::defaultHead().channels.size(), 0.0f) {
    const analysis::ExpressionReader& reader = testing::syntheticReader();
    auto map = RetargetMap::build(reader.model(), reader.aam(), solver_.retargeter());
    EXPECT_TRUE(map) << map.error().message;
    map_.emplace(std::move(*map));
    motion_.setNoise(false);
    const auto& labels = reader.model().labels;
    const auto joy = std::find(labels.begin(), labels.end(), "joy");
    EXPECT_NE(joy, labels.end()) << "the synthetic model plants a joy direction";
    const float a = reader.directionAngles()[static_cast<size_t>(joy - labels.begin())];
    joy_ = {std::cos(a), std::sin(a)};
  }
  analysis::ExpressionReading reading(cv::Point2f p) const {
    analysis::ExpressionReading r;
    r.valid = true;
    r.point = p;
    r.radius = std::hypot(p.x, p.y);
    return r;
  }
  float cmaSmile(cv::Point2f p) const {
    std::vector<float> w(solver_.solveChannels(), 0.0f);
    map_->atDisk(p.x, p.y, w);
    return smileOf(w);
  }

  ExpressionSolver solver_;
  MarkerMotion motion_;
  std::optional<RetargetMap> map_;
  std::vector<float> weights_;
  cv::Point2f joy_;
  analysis::FaceFit face_;  // its landmarks are not used by this drive
};

TEST_F(MimicDriveTest, MovesToCmasPoseAtTheReadPointWithDynamicsAndRelaxesWhenLost) {
  MimicDrive drive(motion_, solver_, *map_);
  EXPECT_EQ(drive.mode(), DriveMode::kMimic);
  const float target = cmaSmile(joy_);
  ASSERT_GT(target, 0.2f) << "CMa smiles at the joy direction";
  ASSERT_TRUE(drive.observe(face_, reading(joy_)));
  drive.step(0.04, false, weights_);
  const float first = smileOf(weights_);
  for (int i = 0; i < 50; ++i) {
    drive.observe(face_, reading(joy_));
    drive.step(0.04, false, weights_);
  }
  EXPECT_NEAR(smileOf(weights_), target, 0.25f * target) << "arrives at CMa's pose";
  EXPECT_LT(first, 0.5f * smileOf(weights_)) << "through the dynamics, not a jump";
  for (int i = 0; i < 50; ++i) drive.step(0.04, true, weights_);
  EXPECT_LT(smileOf(weights_), 0.2f * target) << "lost: relaxes to the neutral";
}

TEST_F(MimicDriveTest, AFaceWithoutAReadingKeepsTheTargetAndADraggedPointDrivesTheSameWay) {
  MimicDrive dragged(motion_, solver_, *map_);
  EXPECT_FALSE(dragged.observe(face_, analysis::ExpressionReading{})) << "no reading, no target";
  ASSERT_TRUE(dragged.observeDisk(joy_));
  for (int i = 0; i < 50; ++i) {
    dragged.observe(face_, analysis::ExpressionReading{});  // keeps the dragged target
    dragged.step(0.04, false, weights_);
  }
  const float target = cmaSmile(joy_);
  EXPECT_NEAR(smileOf(weights_), target, 0.25f * target);
}

}  // namespace
}  // namespace mimic::avatar
