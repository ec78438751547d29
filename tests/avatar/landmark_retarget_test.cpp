// LandmarkRetargeter on its own (no OpenGL): the solve inverts the avatar's landmark basis. Kept
// out of the GL fixture of tests/app/avatar_driver_test.cpp so that it runs (and can fail) where
// no GL context can be made.
#include <gtest/gtest.h>

#include "avatar/model/gltf_loader.h"
#include "avatar/retarget/landmark_retarget.h"

namespace mimic::avatar {
namespace {

TEST(LandmarkRetargeter, RecoversWeightsFromExactDisplacements) {
  // The default head as the build writes it (assets/default_head.glb; building it in memory
  // with buildDefaultHead() takes seconds).
  auto loaded = loadGltf(std::string(MIMIC_TEST_TMP) + "/../assets/default_head.glb");
  ASSERT_TRUE(loaded) << loaded.error().message;
  const AvatarModel& model = *loaded;
  auto channel = [&](const char* name) {
    auto c = model.findChannel(name);
    EXPECT_TRUE(c) << name;
    return c ? *c : 0;
  };
  // Straight from the basis: displacement = B w must give back w (the solve itself).
  auto r = LandmarkRetargeter::create(model);
  ASSERT_TRUE(r) << r.error().message;
  std::vector<float> truth(model.channels.size(), 0.0f);
  truth[channel("jawOpen")] = 0.5f;
  truth[channel("mouthSmileLeft")] = 0.7f;
  truth[channel("browInnerUp")] = 0.4f;
  truth[channel("eyeBlinkRight")] = 0.9f;
  Shape68 d;
  d.fill(Eigen::Vector2d::Zero());  // Eigen vectors are not zero-initialised
  for (int m = 0; m < kMarkers; ++m)
    for (size_t c = 0; c < truth.size(); ++c) d[m] += truth[c] * r->basis(static_cast<int>(c), m);
  std::vector<float> out(truth.size());
  for (int i = 0; i < 20; ++i) r->solve(d, out);  // warm-started sweeps converge
  for (const char* name : {"jawOpen", "mouthSmileLeft", "browInnerUp", "eyeBlinkRight"})
    EXPECT_NEAR(out[channel(name)], truth[channel(name)], 0.1) << name;
  EXPECT_LT(out[channel("mouthSmileRight")], 0.2);
  EXPECT_LT(out[channel("eyeBlinkLeft")], 0.2);
}

}  // namespace
}  // namespace mimic::avatar
