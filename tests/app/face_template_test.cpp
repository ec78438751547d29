// The generic 3D face template of analysis/fitting is the default avatar's landmark vertices
// (copied there because analysis may not depend on the avatar module): the two must agree, or
// the head pose of a rendered default head would carry a bias of the copy's making.
#include <gtest/gtest.h>

#include "analysis/fitting/face_template_3d.h"
#include "avatar/model/default_head.h"

namespace mimic {
namespace {

TEST(FaceTemplate, IsTheDefaultHeadsLandmarkVerticesInTheImageFrame) {
  const avatar::DefaultHead head = avatar::buildDefaultHead();
  const Eigen::VectorXf t = analysis::genericFaceTemplate3d();
  ASSERT_EQ(t.size(), 3 * 68);
  const std::vector<float>& p = head.primitives.at(0).positions;
  for (int j = 0; j < 68; ++j) {
    const size_t v = head.landmarks[static_cast<size_t>(j)];
    ASSERT_LT(3 * v + 2, p.size());
    // Image frame = avatar frame with y and z flipped (F = diag(1, -1, -1)); 5 decimals copied.
    EXPECT_NEAR(t(3 * j), p[3 * v], 1e-5f) << "landmark " << j;
    EXPECT_NEAR(t(3 * j + 1), -p[3 * v + 1], 1e-5f) << "landmark " << j;
    EXPECT_NEAR(t(3 * j + 2), -p[3 * v + 2], 1e-5f) << "landmark " << j;
  }
}

}  // namespace
}  // namespace mimic
