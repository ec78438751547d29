// The retarget drive (thesis 4.2.2): every frame's appearance through the map A, no dynamics.
// Ground truth by another route: RetargetMap::apply called directly on the same appearance, and
// the relaxation's closed form exp(-t / 0.3 s) when the face is lost.
#include "avatar/drive/retarget_drive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "drive_test_support.h"

namespace mimic::avatar {
namespace {

TEST(RetargetDrive, CopiesMapAEveryFrameKeepsOnABadVectorAndRelaxesWhenLost) {
  ExpressionSolver solver = testing::defaultHeadSolver();
  const analysis::ExpressionReader& reader = testing::syntheticReader();
  auto map = RetargetMap::build(reader.model(), reader.aam(), solver.retargeter());
  ASSERT_TRUE(map) << map.error().message;
  const long modes = reader.model().corpus.rows();
  RetargetDrive drive(solver, *map, modes);
  EXPECT_EQ(drive.mode(), DriveMode::kRetarget);
  std::vector<float> weights(testing::defaultHead().channels.size(), 0.0f);
  std::vector<float> expected(solver.solveChannels(), 0.0f);
  // The most expressive corpus face: the largest A output.
  Eigen::Index best = 0;
  float bestSum = -1;
  for (Eigen::Index i = 0; i < reader.model().corpus.cols(); ++i) {
    map->apply(reader.model().corpus.col(i), expected);
    float sum = 0;
    for (float w : expected) sum += w;
    if (sum > bestSum) bestSum = sum, best = i;
  }
  ASSERT_GT(bestSum, 0.3f);
  analysis::FaceFit face;
  face.status = analysis::FitStatus::kOk;
  face.appearance = reader.model().corpus.col(best);
  map->apply(face.appearance, expected);
  ASSERT_TRUE(drive.observe(face, {}));
  drive.step(0.04, false, weights);
  for (size_t k = 0; k < expected.size(); ++k)
    EXPECT_FLOAT_EQ(weights[k], expected[k]) << "channel " << k << ": one frame, A's output";

  analysis::FaceFit wrong = face;
  wrong.appearance = Eigen::VectorXf::Zero(modes + 1);
  EXPECT_FALSE(drive.observe(wrong, {})) << "an appearance of another size is not read";
  drive.step(0.04, false, weights);
  EXPECT_FLOAT_EQ(weights[0], expected[0]) << "and the weights stay";

  for (int i = 0; i < 10; ++i) drive.step(0.03, true, weights);  // 0.3 s lost: one time constant
  for (size_t k = 0; k < expected.size(); ++k)
    EXPECT_NEAR(weights[k], expected[k] * std::exp(-1.0), 1e-4) << "channel " << k;
  EXPECT_TRUE(drive.observeDisk({0.5f, 0})) << "a dragged point counts as a present face";
}

}  // namespace
}  // namespace mimic::avatar
