// MorphBlender (the CPU morph path) against the glTF definition computed densely here: every
// vertex of every primitive = rest + sum over targets of weight x offset, on the generated
// default head and a third-party avatar with several meshes sharing channels.
#include <gtest/gtest.h>

#include <random>

#include "avatar/model/default_head.h"
#include "avatar/model/gltf_loader.h"
#include "avatar/model/morph_blend.h"

namespace mimic::avatar {
namespace {

std::vector<float> denseBlend(const AvatarModel& m, const std::vector<float>& w) {
  std::vector<float> out;
  for (const Mesh& mesh : m.meshes)
    for (const Primitive& p : mesh.primitives) {
      std::vector<float> v = p.positions;
      for (const MorphTarget& t : p.targets)
        if (t.channel >= 0 && t.positionDelta.size() == v.size())
          for (size_t i = 0; i < v.size(); ++i) v[i] += w[static_cast<size_t>(t.channel)] * t.positionDelta[i];
      out.insert(out.end(), v.begin(), v.end());
    }
  return out;
}

void expectSameAsDense(const AvatarModel& m) {
  const MorphBlender blender(m);
  ASSERT_EQ(blender.vertexCount(), m.vertexCount());
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> w(m.channels.size(), 0.f), out(3 * blender.vertexCount());
  for (int trial = 0; trial < 3; ++trial) {
    for (size_t k = 0; k < w.size(); ++k) w[k] = (k + trial) % 3 == 0 ? 0.f : u(rng);
    blender.blend(w, out);
    const std::vector<float> expected = denseBlend(m, w);
    ASSERT_EQ(out.size(), expected.size());
    float worst = 0;
    for (size_t i = 0; i < out.size(); ++i) worst = std::max(worst, std::abs(out[i] - expected[i]));
    EXPECT_LT(worst, 1e-5f) << m.sourcePath << " trial " << trial;
  }
  // Zero weights: the rest pose exactly.
  std::fill(w.begin(), w.end(), 0.f);
  blender.blend(w, out);
  EXPECT_EQ(out, denseBlend(m, w));
}

TEST(MorphBlender, DefaultHeadMatchesTheDenseDefinition) {
  expectSameAsDense(toAvatarModel(buildDefaultHead()));
}

TEST(MorphBlender, ThirdPartyAvatarMatchesTheDenseDefinitionAndStoresOnlyMovedVertices) {
  auto m = loadGltf(std::string(MIMIC_SHARED_DIR) + "/avatars/rpm_brunette_arkit.glb");
  ASSERT_TRUE(m) << m.error().message;
  expectSameAsDense(*m);
  size_t dense = 0;
  for (const Mesh& mesh : m->meshes)
    for (const Primitive& p : mesh.primitives) dense += p.vertexCount() * p.targets.size();
  EXPECT_LT(MorphBlender(*m).storedOffsets(), dense / 2) << "facial targets are local";
}

}  // namespace
}  // namespace mimic::avatar
