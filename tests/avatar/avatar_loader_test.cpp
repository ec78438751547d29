// glTF loading: the default head, the three shared avatars, ARKit name mapping, and the exact
// errors for broken or unsupported files.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "avatar/model/arkit_names.h"
#include "avatar/model/gltf_loader.h"

namespace mimic::avatar {
namespace {

const std::string kShared = MIMIC_SHARED_DIR "/avatars/";
const std::string kDefault = std::string(MIMIC_TEST_TMP) + "/../assets/default_head.glb";

bool anyWarningContains(const AvatarModel& m, const std::string& text) {
  for (const auto& w : m.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

TEST(ArkitNames, MapsTheSpellingsFoundInFiles) {
  EXPECT_EQ(canonicalArkitName("eyeBlinkLeft"), "eyeBlinkLeft");
  EXPECT_EQ(canonicalArkitName("eyeBlink_L"), "eyeBlinkLeft");
  EXPECT_EQ(canonicalArkitName("mouthSmile_R"), "mouthSmileRight");
  EXPECT_EQ(canonicalArkitName("EyeBlinkRight"), "eyeBlinkRight");
  EXPECT_EQ(canonicalArkitName("blendShape1.jawOpen"), "jawOpen");
  EXPECT_EQ(canonicalArkitName("mouth_left"), "mouthLeft");
  EXPECT_EQ(canonicalArkitName("browInnerUp"), "browInnerUp");
  EXPECT_EQ(canonicalArkitName("viseme_PP"), std::nullopt);
  EXPECT_EQ(canonicalArkitName("Angry"), std::nullopt);
}

TEST(AvatarLoader, DefaultHeadHasArkitTargetsAndLandmarks) {
  auto m = loadGltf(kDefault);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_TRUE(m->warnings.empty());
  ASSERT_EQ(m->channels.size(), 52u);
  for (const auto& c : m->channels) EXPECT_EQ(c.name, c.arkit);
  ASSERT_EQ(m->meshes.size(), 1u);
  EXPECT_EQ(m->meshes[0].primitives.size(), 4u);  // skin, eyes, teeth, mouth
  EXPECT_GT(m->vertexCount(), 5000u);
  ASSERT_EQ(m->landmarks.size(), 68u);
  auto p = [&](int i) { return m->worldPosition(m->landmarks[i]); };
  EXPECT_LT(p(8)[1], p(57)[1]);   // chin below the lower lip
  EXPECT_LT(p(57)[1], p(51)[1]);  // lower lip below the upper lip
  EXPECT_LT(p(33)[1], p(27)[1]);  // nose base below the bridge
  EXPECT_LT(p(36)[0], p(39)[0]);  // right eye (-x): outer corner further out than inner
  EXPECT_LT(p(42)[0], p(45)[0]);
  EXPECT_LT(p(0)[0], 0.0f);       // jaw contour starts on the right side
  EXPECT_GT(p(16)[0], 0.0f);
  for (int i = 27; i <= 35; ++i) EXPECT_LE(p(i)[2], p(30)[2] + 1e-6f) << i;  // tip in front
  // Every morph target moves something, and a blink moves the upper lid down.
  const auto& skin = m->meshes[0].primitives[0];
  for (const auto& t : skin.targets) {
    float maxAbs = 0;
    for (float d : t.positionDelta) maxAbs = std::max(maxAbs, std::abs(d));
    const std::string& name = m->channels[t.channel].name;
    if (name.rfind("eyeLook", 0) == 0 || name == "tongueOut") continue;  // not on the skin
    EXPECT_GT(maxAbs, 0.001f) << m->channels[t.channel].name;
  }
  const int blink = *m->findChannel("eyeBlinkLeft");
  const uint32_t lid = m->landmarks[43].vertex;
  EXPECT_LT(skin.targets[blink].positionDelta[3 * lid + 1], -0.004f);
}

TEST(AvatarLoader, ReadyPlayerMeAvatarLoadsWithArkitAndTextures) {
  auto m = loadGltf(kShared + "rpm_brunette_arkit.glb");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->channels.size(), 67u);
  EXPECT_TRUE(m->findChannel("jawOpen"));
  EXPECT_TRUE(m->findChannel("eyeBlinkLeft"));
  int arkit = 0;
  for (const auto& c : m->channels) arkit += !c.arkit.empty();
  EXPECT_EQ(arkit, 52);
  int decoded = 0;
  for (const auto& t : m->textures) decoded += !t.rgba.empty();
  EXPECT_GT(decoded, 0);
  EXPECT_TRUE(anyWarningContains(*m, "skin(s) ignored"));
}

TEST(AvatarLoader, RobotLoadsWithNonArkitMorphs) {
  auto m = loadGltf(kShared + "robot_expressive_cc0.glb");
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(m->channels.size(), 3u);
  EXPECT_EQ(m->channels[0].name, "Angry");
  EXPECT_EQ(m->channels[0].arkit, "");
  EXPECT_TRUE(anyWarningContains(*m, "4 skin(s) ignored"));
  EXPECT_TRUE(anyWarningContains(*m, "14 animation(s) ignored"));
}

TEST(AvatarLoader, FacecapMeshoptIsDecoded) {
  auto m = loadGltf(kShared + "facecap_meshopt.glb");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->channels.size(), 52u);
  for (const auto& c : m->channels) EXPECT_FALSE(c.arkit.empty()) << c.name;
  EXPECT_TRUE(m->findChannel("eyeBlinkLeft"));  // stored as eyeBlink_L
  EXPECT_TRUE(anyWarningContains(*m, "KHR_texture_basisu"));
  // Quantized positions (uint16, up to ~10000) come back through the node's dequantizing
  // scale: the head is a couple of units tall, not thousands.
  const Bounds b = m->morphedMeshBounds();
  const float height = b.max[1] - b.min[1];
  EXPECT_GT(height, 0.5f);
  EXPECT_LT(height, 10.0f);
  size_t morphVerts = 0;
  for (const auto& mesh : m->meshes)
    for (const auto& p : mesh.primitives)
      if (!p.targets.empty()) morphVerts += p.vertexCount();
  EXPECT_GT(morphVerts, 2000u);
}

TEST(AvatarLoader, MissingFileNamesIt) {
  auto m = loadGltf("/nonexistent/head.glb");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message, "/nonexistent/head.glb: cannot open the file");
}

// Found by fuzz/fuzz_gltf: a GLB on which tinygltf throws std::out_of_range (vector::at)
// terminated the program; the loader now reports it as an unloadable file.
TEST(AvatarLoader, FileOnWhichTinygltfThrowsIsRefused) {
  const std::string path = std::string(MIMIC_SOURCE_DIR) + "/tests/fixtures/gltf_tinygltf_out_of_range.glb";
  auto m = loadGltf(path);
  ASSERT_FALSE(m);
  const std::string expected = path + ": not a loadable glTF file: ";
  EXPECT_EQ(m.error().message.substr(0, expected.size()), expected) << m.error().message;
}

// Found by fuzz/fuzz_gltf: float index data was cast to uint32 (undefined behaviour for
// -1.3e20); an index accessor must hold unsigned integers.
TEST(AvatarLoader, FloatIndicesAreRefused) {
  const std::string path = std::string(MIMIC_SOURCE_DIR) + "/tests/fixtures/gltf_float_indices.glb";
  auto m = loadGltf(path);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find(": index accessor 2 has component type 5126 (expected unsigned "
                                   "byte, short or int)"),
            std::string::npos)
      << m.error().message;
}

TEST(AvatarLoader, TruncatedFileIsRefusedNamingIt) {
  std::ifstream in(kShared + "rpm_brunette_arkit.glb", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 100000u);
  const std::string path = std::string(MIMIC_TEST_TMP) + "/truncated.glb";
  std::ofstream(path, std::ios::binary).write(bytes.data(), 100000);
  auto m = loadGltf(path);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message.rfind(path + ": not a loadable glTF file: ", 0), 0u)
      << m.error().message;
}

TEST(AvatarLoader, UnsupportedRequiredExtensionIsNamed) {
  const std::string path = std::string(MIMIC_TEST_TMP) + "/draco.gltf";
  std::ofstream(path) << R"({"asset":{"version":"2.0"},
    "extensionsUsed":["KHR_draco_mesh_compression"],
    "extensionsRequired":["KHR_draco_mesh_compression"],
    "meshes":[],"nodes":[],"scenes":[{"nodes":[]}],"scene":0})";
  auto m = loadGltf(path);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message,
            path + ": requires glTF extension KHR_draco_mesh_compression, which is not supported");
}

}  // namespace
}  // namespace mimic::avatar
