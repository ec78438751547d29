// glTF animation export (avatar/model/gltf_animation.h): a synthetic series on the generated head
// is written as a .glb, read back with tinygltf, and its one animation gives back the series:
// weights at known frames in the mesh's target order (by name, by canonical ARKit name, else the
// mesh's default), the head quaternion of a known yaw, times from 0 with min/max; the head
// rotation is composed with a node's rest pose; an avatar without a head gets a "mimic_head" root.
#include "avatar/model/gltf_animation.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>

#include "avatar/model/arkit_names.h"
#include "avatar/model/default_head.h"
#include "avatar/model/default_head_gltf.h"

namespace mimic::avatar {
namespace {

std::vector<float> readFloats(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors[accessor];
  const auto& v = m.bufferViews[a.bufferView];
  const size_t n = a.count * tinygltf::GetNumComponentsInType(a.type);
  std::vector<float> out(n);
  std::memcpy(out.data(), m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset, n * 4);
  return out;
}

size_t arkitIndex(std::string_view name) {
  for (size_t i = 0; i < kArkitNames.size(); ++i)
    if (kArkitNames[i] == name) return i;
  return kArkitNames.size();
}

// 5 frames 1/30 s apart starting at 7 s; channels: two by exact name, one in Live Link Face's
// spelling (matched by canonical ARKit name), one the head does not have.
AnimationTrack syntheticTrack() {
  AnimationTrack t;
  t.channels = {"jawOpen", "eyeBlinkLeft", "MouthSmileLeft", "notATarget"};
  for (int f = 0; f < 5; ++f) {
    t.timesUs.push_back(7'000'000 + f * 33'333);
    for (size_t c = 0; c < t.channels.size(); ++c) t.weights.push_back(0.1f * f + 0.01f * c);
    t.head.push_back({f == 2 ? 30.0f : 0.0f, f == 3 ? -10.0f : 0.0f, 0.0f});
  }
  return t;
}

const tinygltf::Model& defaultHeadModel() {
  static const tinygltf::Model m = defaultHeadGltf(buildDefaultHead());
  return m;
}

TEST(GltfAnimation, DefaultHeadRoundTripsTheSeriesThroughAGlb) {
  tinygltf::Model model = defaultHeadModel();
  const AnimationTrack track = syntheticTrack();
  auto summary = addAnimation(model, track);
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_EQ(summary->weightNodes, 1);
  EXPECT_EQ(summary->targets, 52);
  EXPECT_EQ(summary->targetsByName, 2);
  EXPECT_EQ(summary->targetsByArkit, 1);
  EXPECT_EQ(summary->targetsDefault, 49);
  EXPECT_EQ(summary->headNode, "Head");
  EXPECT_FALSE(summary->headAdded);

  const std::string path = std::string(MIMIC_TEST_TMP) + "/gltf_animation_roundtrip.glb";
  ASSERT_TRUE(writeGlb(model, path));
  tinygltf::TinyGLTF gltf;
  tinygltf::Model back;
  std::string err, warn;
  ASSERT_TRUE(gltf.LoadBinaryFromFile(&back, &err, &warn, path)) << err;
  ASSERT_EQ(back.animations.size(), 1u);
  const auto& anim = back.animations[0];
  ASSERT_EQ(anim.channels.size(), 2u);
  const tinygltf::AnimationChannel* weights = nullptr;
  const tinygltf::AnimationChannel* rotation = nullptr;
  for (const auto& c : anim.channels) (c.target_path == "weights" ? weights : rotation) = &c;
  ASSERT_TRUE(weights && rotation);
  EXPECT_EQ(weights->target_node, 0);
  EXPECT_EQ(rotation->target_path, "rotation");
  EXPECT_EQ(back.nodes[rotation->target_node].name, "Head");

  const auto& ws = anim.samplers[weights->sampler];
  const auto& rs = anim.samplers[rotation->sampler];
  EXPECT_EQ(ws.interpolation, "LINEAR");
  EXPECT_EQ(rs.interpolation, "LINEAR");
  const auto& input = back.accessors[ws.input];
  ASSERT_EQ(input.minValues.size(), 1u);
  ASSERT_EQ(input.maxValues.size(), 1u);
  EXPECT_DOUBLE_EQ(input.minValues[0], 0.0);
  EXPECT_NEAR(input.maxValues[0], 4 * 0.033333, 1e-6);
  const auto times = readFloats(back, ws.input);
  ASSERT_EQ(times.size(), 5u);
  for (int f = 0; f < 5; ++f) EXPECT_NEAR(times[f], f * 0.033333, 1e-6) << f;

  const auto w = readFloats(back, ws.output);
  ASSERT_EQ(w.size(), 5u * 52u);
  const size_t jaw = arkitIndex("jawOpen"), blink = arkitIndex("eyeBlinkLeft"),
               smile = arkitIndex("mouthSmileLeft"), other = arkitIndex("browInnerUp");
  for (int f : {0, 3, 4}) {
    EXPECT_FLOAT_EQ(w[f * 52 + jaw], track.weights[f * 4 + 0]) << f;
    EXPECT_FLOAT_EQ(w[f * 52 + blink], track.weights[f * 4 + 1]) << f;
    EXPECT_FLOAT_EQ(w[f * 52 + smile], track.weights[f * 4 + 2]) << f;
    EXPECT_FLOAT_EQ(w[f * 52 + other], 0.0f) << f;  // not in the trace: the mesh's default
  }

  const auto q = readFloats(back, rs.output);
  ASSERT_EQ(q.size(), 5u * 4u);
  // Frame 2: yaw 30 degrees about +Y (the renderer's glm::rotate about (0, 1, 0)).
  const double h = 15.0 * M_PI / 180.0;
  EXPECT_NEAR(q[8 + 0], 0.0, 1e-6);
  EXPECT_NEAR(q[8 + 1], std::sin(h), 1e-6);
  EXPECT_NEAR(q[8 + 2], 0.0, 1e-6);
  EXPECT_NEAR(q[8 + 3], std::cos(h), 1e-6);
  // Frame 3: pitch -10 degrees about +X.
  EXPECT_NEAR(q[12 + 0], std::sin(-5.0 * M_PI / 180.0), 1e-6);
  EXPECT_NEAR(q[12 + 3], std::cos(-5.0 * M_PI / 180.0), 1e-6);
}

TEST(GltfAnimation, HeadQuaternionComposesLikeTheRenderer) {
  // R = Ry(yaw) Rx(pitch) Rz(roll): rotating +Z (the face's direction) by yaw 90 then pitch 0
  // gives +X; pitch alone tips +Z towards -Y for a positive angle (right-handed about +X).
  const auto q = headQuaternion({90.0f, 0.0f, 0.0f});
  EXPECT_NEAR(q[1], std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(q[3], std::sqrt(0.5), 1e-9);
  // Order: yaw applied last (outermost). yaw 90, roll 90: the face's up (+Y) goes to -X by roll,
  // then yaw turns -X to +Z.
  const auto r = headQuaternion({90.0f, 0.0f, 90.0f});
  const double x = r[0], y = r[1], z = r[2], w = r[3];
  // Rotate (0, 1, 0) by the quaternion: v' = v + 2w(u x v) + 2u x (u x v), u = (x, y, z).
  const double uxv[3] = {-z, 0, x};  // u x (0,1,0)
  const double uxuxv[3] = {y * uxv[2] - z * uxv[1], z * uxv[0] - x * uxv[2],
                           x * uxv[1] - y * uxv[0]};
  const double v[3] = {2 * w * uxv[0] + 2 * uxuxv[0], 1 + 2 * w * uxv[1] + 2 * uxuxv[1],
                       2 * w * uxv[2] + 2 * uxuxv[2]};
  EXPECT_NEAR(v[0], 0.0, 1e-9);
  EXPECT_NEAR(v[1], 0.0, 1e-9);
  EXPECT_NEAR(v[2], 1.0, 1e-9);
}

TEST(GltfAnimation, HeadQuaternionIsTheRenderersHeadMatrix) {
  // The matrix render/gl/avatar_renderer.cpp builds from a HeadRotation, step for step.
  for (const HeadRotation h :
       {HeadRotation{25, -12, 7}, HeadRotation{-40, 20, -15}, HeadRotation{3, 30, 60}}) {
    glm::mat4 r(1);
    r = glm::rotate(r, glm::radians(h.yawDeg), glm::vec3(0, 1, 0));
    r = glm::rotate(r, glm::radians(h.pitchDeg), glm::vec3(1, 0, 0));
    r = glm::rotate(r, glm::radians(h.rollDeg), glm::vec3(0, 0, 1));
    const auto q = headQuaternion(h);
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) EXPECT_NEAR(m[row][col], r[col][row], 1e-5) << row << col;
  }
}

TEST(GltfAnimation, HeadRotationIsAppliedInWorldSpaceToTheRestPose) {
  // Root "Body" turned 90 degrees about +X, child "Head" at rest 90 degrees about +Z: the
  // animated head's world rotation must be R * (body * rest).
  tinygltf::Model model = defaultHeadModel();
  model.nodes[0].name = "Face";
  tinygltf::Node body, head;
  body.name = "Body";
  body.rotation = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
  head.name = "head";
  head.rotation = {0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  model.nodes.push_back(body);
  model.nodes.push_back(head);
  model.nodes[1].children = {2};
  model.scenes[0].nodes = {0, 1};
  AnimationTrack track = syntheticTrack();
  auto summary = addAnimation(model, track);
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_EQ(summary->headNode, "head");
  const auto& anim = model.animations.back();
  const auto& ch = anim.channels.back();
  ASSERT_EQ(ch.target_node, 2);
  const auto q = readFloats(model, anim.samplers[ch.sampler].output);
  using Q = std::array<double, 4>;  // x y z w
  auto mul = [](const Q& a, const Q& b) {
    return Q{a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
             a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
             a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
             a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
  };
  const Q bodyQ{body.rotation[0], body.rotation[1], body.rotation[2], body.rotation[3]};
  const Q restQ{head.rotation[0], head.rotation[1], head.rotation[2], head.rotation[3]};
  for (int f : {0, 2, 3}) {
    const Q local{q[f * 4], q[f * 4 + 1], q[f * 4 + 2], q[f * 4 + 3]};
    const Q got = mul(bodyQ, local);
    const Q want = mul(headQuaternion(track.head[f]), mul(bodyQ, restQ));
    const double dot = got[0] * want[0] + got[1] * want[1] + got[2] * want[2] + got[3] * want[3];
    EXPECT_NEAR(std::abs(dot), 1.0, 1e-6) << f;
  }
}

TEST(GltfAnimation, AnAvatarWithoutAHeadGetsAMimicHeadRoot) {
  tinygltf::Model model = defaultHeadModel();
  model.nodes[0].name = "Bust";
  auto summary = addAnimation(model, syntheticTrack());
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_TRUE(summary->headAdded);
  EXPECT_EQ(summary->headNode, "mimic_head");
  ASSERT_EQ(model.nodes.size(), 2u);
  EXPECT_EQ(model.nodes[1].children, std::vector<int>{0});
  EXPECT_EQ(model.scenes[0].nodes, std::vector<int>{1});
  EXPECT_EQ(model.animations[0].channels.back().target_node, 1);
}

TEST(GltfAnimation, RejectsTimesThatDoNotIncrease) {
  tinygltf::Model model = defaultHeadModel();
  AnimationTrack track = syntheticTrack();
  track.timesUs[3] = track.timesUs[2];
  auto summary = addAnimation(model, track);
  ASSERT_FALSE(summary);
  EXPECT_NE(summary.error().message.find("strictly increasing"), std::string::npos);
}

TEST(GltfAnimation, AMalformedAvatarFileIsAnErrorNamingIt) {
  const std::string path = std::string(MIMIC_TEST_TMP) + "/gltf_animation_bad.glb";
  {
    std::ofstream out(path, std::ios::binary);
    out << "glTF not really";
  }
  auto loaded = loadGltfDocument(path);
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message.find(path + ": not a loadable glTF file"), std::string::npos)
      << loaded.error().message;
}

TEST(GltfAnimation, AnUnwritablePathIsAnErrorNamingIt) {
  tinygltf::Model model = defaultHeadModel();
  const std::string path = "/nonexistent-dir/anim.glb";
  auto written = writeGlb(model, path);
  ASSERT_FALSE(written);
  EXPECT_NE(written.error().message.find(path), std::string::npos) << written.error().message;
}

}  // namespace
}  // namespace mimic::avatar

namespace mimic::avatar {
namespace {

// Third-party avatars are kept whole (skins, textures, materials, VRM extensions) and animated
// through their own target names; a meshopt-compressed one is written decoded.
TEST(GltfAnimation, ThirdPartyAvatarsKeepEverythingAndGetTheirTargetsAnimated) {
  const std::string shared = std::string(MIMIC_SHARED_DIR) + "/avatars/";
  for (const char* name : {"rpm_brunette_arkit.glb", "godette_vrm0.vrm", "robot_expressive_cc0.glb",
                           "facecap_meshopt.glb"}) {
    SCOPED_TRACE(name);
    auto loaded = loadGltfDocument(shared + name);
    ASSERT_TRUE(loaded) << loaded.error().message;
    tinygltf::Model model = std::move(*loaded);
    const size_t skins = model.skins.size(), images = model.images.size(),
                 textures = model.textures.size(), meshes = model.meshes.size(),
                 animations = model.animations.size();
    const auto extensions = model.extensionsUsed;
    AnimationTrack track;
    track.channels = {"jawOpen", "eyeBlinkLeft"};
    track.timesUs = {0, 40'000};
    track.weights = {0.25f, 0.5f, 0.75f, 1.0f};
    track.head = {{0, 0, 0}, {10, 0, 0}};
    auto summary = addAnimation(model, track);
    ASSERT_TRUE(summary) << summary.error().message;
    const std::string out = std::string(MIMIC_TEST_TMP) + "/gltf_animation_" + name + ".glb";
    ASSERT_TRUE(writeGlb(model, out));
    auto back = loadGltfDocument(out);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->skins.size(), skins);
    EXPECT_EQ(back->images.size(), images);
    EXPECT_EQ(back->textures.size(), textures);
    EXPECT_EQ(back->meshes.size(), meshes);
    EXPECT_EQ(back->animations.size(), animations + 1);
    EXPECT_EQ(back->extensionsUsed, extensions);
    for (const auto& img : back->images)
      EXPECT_TRUE(img.bufferView >= 0 || img.uri.starts_with("data:")) << img.name;
    if (std::string(name) == "rpm_brunette_arkit.glb") {  // ARKit-named targets
      EXPECT_GT(summary->targetsByName, 0);
      EXPECT_EQ(summary->headNode, "Head");
    }
  }
}

}  // namespace
}  // namespace mimic::avatar
