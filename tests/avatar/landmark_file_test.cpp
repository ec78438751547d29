// The avatar landmark file (avatar/model/landmark_file.h): the sidecar written by hand and the
// cache of the automatic correspondence share it. Round trip through the disk, and each bad
// input's exact message (it must name the file and the entry). The precedence of the routes
// and the cache are in tests/avatar/correspondence_test.cpp (a fake finder) and
// tests/render/landmark_finder_test.cpp (the GL finder).
#include "avatar/model/landmark_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace mimic::avatar {
namespace {

// Two meshes: "Head" (one primitive of 100 vertices), "Teeth" (two primitives of 10).
AvatarModel twoMeshModel() {
  AvatarModel m;
  m.sourcePath = "synthetic.glb";
  Mesh head{"Head", {}};
  head.primitives.emplace_back().positions.assign(3 * 100, 0.0f);
  Mesh teeth{"Teeth", {}};
  teeth.primitives.emplace_back().positions.assign(3 * 10, 0.0f);
  teeth.primitives.emplace_back().positions.assign(3 * 10, 0.0f);
  m.meshes = {head, teeth};
  return m;
}

std::vector<VertexRef> someLandmarks() {
  std::vector<VertexRef> v;
  for (int i = 0; i < 68; ++i)
    v.push_back(i % 17 == 3 ? VertexRef{1, 1, static_cast<uint32_t>(i % 10)}
                            : VertexRef{0, 0, static_cast<uint32_t>(99 - i)});
  return v;
}

// A valid file's JSON with entry `index` replaced by `entry` (or the list cut to `count`).
std::string withEntry(int index, const nlohmann::json& entry, int count = 68) {
  nlohmann::json j =
      nlohmann::json::parse(formatLandmarkFile({someLandmarks(), "", "hand"}, twoMeshModel()));
  if (index >= 0) j["landmarks"][index] = entry;
  while (static_cast<int>(j["landmarks"].size()) > count)
    j["landmarks"].erase(j["landmarks"].size() - 1);
  return j.dump();
}

std::string errorOf(const std::string& text) {
  auto r = parseLandmarkFile(text, "x.landmarks.json", twoMeshModel());
  return r ? "(no error)" : r.error().message;
}

TEST(LandmarkFile, RoundTripsThroughTheDiskWithMeshesByName) {
  const AvatarModel model = twoMeshModel();
  const std::string path = std::string(MIMIC_TEST_TMP) + "/landmark_file/sub/a.landmarks.json";
  std::filesystem::remove_all(std::string(MIMIC_TEST_TMP) + "/landmark_file");
  const LandmarkFile written{someLandmarks(), "fnv1a64:00112233aabbccdd", "hand"};
  ASSERT_TRUE(writeLandmarkFile(path, written, model));  // creates the missing folders
  auto read = readLandmarkFile(path, model);
  ASSERT_TRUE(read) << read.error().message;
  ASSERT_EQ(read->landmarks.size(), 68u);
  for (int i = 0; i < 68; ++i) {
    EXPECT_EQ(read->landmarks[i].mesh, written.landmarks[i].mesh) << i;
    EXPECT_EQ(read->landmarks[i].primitive, written.landmarks[i].primitive) << i;
    EXPECT_EQ(read->landmarks[i].vertex, written.landmarks[i].vertex) << i;
  }
  EXPECT_EQ(read->avatarHash, "fnv1a64:00112233aabbccdd");
  EXPECT_EQ(read->source, "hand");
  // What a person editing it sees: the documented keys, meshes by name, one entry per line.
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("\"format\": \"mimic.avatar_landmarks\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"version\": 1"), std::string::npos);
  EXPECT_NE(text.find("{\"mesh\":\"Head\",\"primitive\":0,\"vertex\":99}"), std::string::npos)
      << text;
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
}

TEST(LandmarkFile, MeshByIndexAndDefaultPrimitive) {
  const std::string text = withEntry(5, {{"mesh", 1}, {"vertex", 7}});
  auto r = parseLandmarkFile(text, "x.landmarks.json", twoMeshModel());
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->landmarks[5].mesh, 1);
  EXPECT_EQ(r->landmarks[5].primitive, 0);
  EXPECT_EQ(r->landmarks[5].vertex, 7u);
}

TEST(LandmarkFile, EachBadInputIsNamedWithItsFileAndEntry) {
  EXPECT_EQ(errorOf(withEntry(-1, {}, 67)),
            "x.landmarks.json: \"landmarks\" has 67 entries, expected 68 (iBUG order)");
  EXPECT_EQ(errorOf(withEntry(5, {{"mesh", "Nose"}, {"vertex", 1}})),
            "x.landmarks.json: landmarks[5]: no mesh named \"Nose\" in synthetic.glb (meshes: "
            "Head, Teeth)");
  EXPECT_EQ(errorOf(withEntry(6, {{"mesh", 2}, {"vertex", 1}})),
            "x.landmarks.json: landmarks[6]: mesh 2 out of range (synthetic.glb has 2 meshes)");
  EXPECT_EQ(errorOf(withEntry(7, {{"mesh", "Head"}, {"primitive", 0}, {"vertex", 100}})),
            "x.landmarks.json: landmarks[7]: vertex 100 out of range (mesh Head primitive 0 has "
            "100 vertices)");
  EXPECT_EQ(errorOf(withEntry(8, {{"mesh", "Teeth"}, {"primitive", 2}, {"vertex", 0}})),
            "x.landmarks.json: landmarks[8]: primitive 2 out of range (mesh Teeth has 2)");
  EXPECT_EQ(errorOf(withEntry(9, {{"mesh", "Head"}, {"vertex", -1}})),
            "x.landmarks.json: landmarks[9]: vertex -1 out of range (mesh Head primitive 0 has 100 "
            "vertices)");
  EXPECT_EQ(errorOf(withEntry(10, {{"mesh", "Head"}})),
            "x.landmarks.json: landmarks[10]: missing \"vertex\"");
  EXPECT_EQ(errorOf(withEntry(11, 42)),
            "x.landmarks.json: landmarks[11]: expected an object {mesh, primitive, vertex}");
  const std::string bad =
      errorOf("{\"format\": \"mimic.avatar_landmarks\", \"version\": 1, \"landmarks\": [");
  EXPECT_EQ(bad.rfind("x.landmarks.json: not valid JSON (", 0), 0u) << bad;
  EXPECT_NE(bad.find("parse error"), std::string::npos) << bad;  // the parser says where
  EXPECT_EQ(errorOf("{\"format\": \"mimic.avatar_landmarks\", \"version\": 2, \"landmarks\": []}"),
            "x.landmarks.json: version 2 is not supported (this mimic reads version 1)");
  EXPECT_EQ(errorOf("{\"version\": 1, \"landmarks\": []}"),
            "x.landmarks.json: \"format\" must be \"mimic.avatar_landmarks\"");
  EXPECT_EQ(errorOf("[1, 2]"), "x.landmarks.json: expected a JSON object");
  auto missing = readLandmarkFile("/nonexistent/x.json", twoMeshModel());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message, "/nonexistent/x.json: cannot read landmark file");
}

// Found by fuzz_landmark_file (fuzz/corpus/fuzz_landmark_file/regression-number-overflow.json):
// a number too large for a double made the reader's second parse throw out_of_range, which it
// did not catch (only parse_error): the program terminated. Now it is an error like any other.
TEST(LandmarkFileRegression, ANumberTooLargeForADoubleIsNotValidJson) {
  const std::string huge = errorOf("{\"format\": \"mimic.avatar_landmarks\", \"version\": 1E400}");
  EXPECT_EQ(huge.rfind("x.landmarks.json: not valid JSON (", 0), 0u) << huge;
  EXPECT_NE(huge.find("number overflow"), std::string::npos) << huge;
  std::ifstream in(std::string(MIMIC_SOURCE_DIR) +
                       "/fuzz/corpus/fuzz_landmark_file/regression-number-overflow.json",
                   std::ios::binary);
  const std::string crash{std::istreambuf_iterator<char>(in), {}};
  ASSERT_FALSE(crash.empty());
  EXPECT_EQ(errorOf(crash).rfind("x.landmarks.json: not valid JSON (", 0), 0u) << errorOf(crash);
}

TEST(LandmarkFile, SidecarPathAndContentHash) {
  EXPECT_EQ(sidecarPathFor("heads/anna.glb"), "heads/anna.landmarks.json");
  EXPECT_EQ(sidecarPathFor("anna.gltf"), "anna.landmarks.json");
  const std::string path = std::string(MIMIC_TEST_TMP) + "/landmark_hash.bin";
  std::ofstream(path) << "a";
  auto a = hashFileContent(path);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(*a, "fnv1a64:af63dc4c8601ec8c");  // FNV-1a 64 of "a" (the published test vector)
  std::ofstream(path) << "b";
  EXPECT_NE(*hashFileContent(path), *a);
  EXPECT_FALSE(hashFileContent("/nonexistent/avatar.glb"));
}

}  // namespace
}  // namespace mimic::avatar
