// The automatic avatar correspondence (render/gl/landmark_finder.h) against vertices picked by
// hand, and that finder through the correspondence policy with its cache and its .noface marker
// (avatar/retarget/correspondence.h; the policy alone, with a fake finder and no GL, is in
// tests/avatar/correspondence_test.cpp). GL (EGL, no display needed).
//
// Hand-picked vertices (ground truth by another route than the finder): each avatar rendered as
// the finder renders it (build/tools/avatar_vertex_sheet, MIMIC_FACE_ONLY=1: the face meshes
// only, no glasses or hair), crops around each feature enlarged 30-60x with every visible skin
// vertex drawn and numbered, looked at, and the vertex chosen:
//   eye corners (36, 39, 42, 45): the vertex at the tip of the eye opening, where the upper and
//     lower lid lines meet;
//   nose tip (30): the most forward (largest z) vertex of the nose's midline column;
//   mouth corners (48, 54): where the lip line ends (the lips' red, on RPM);
//   chin (8): the vertex on the chin's lower contour nearest the midline (facecap has none on
//     the midline: 639 is about 7 px, 0.05 IOD, to the side).
// All on mesh 2 (Wolf3D_Head on RPM, the head on facecap), primitive 0.
//
// Error bound, as a fraction of the hand-picked inter-ocular distance (IOD, between the mid
// points of the hand-picked eye corners), 3D distance between the found and the hand-picked
// vertex: each point within 0.15 IOD, the mean within 0.08 IOD. dlib's own error on real faces is
// about 0.05 IOD on average, and the hand picks are good to about 0.02 (0.05 for facecap's chin);
// measured: see the log line each test prints.
#include "render/gl/landmark_finder.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "avatar/model/gltf_loader.h"
#include "avatar/model/landmark_file.h"
#include "../avatar/avatar_files.h"
#include "avatar/retarget/correspondence.h"
#include "render_test_support.h"

namespace mimic::render {
namespace {

namespace fs = std::filesystem;
const std::string kAvatars = std::string(MIMIC_SHARED_DIR) + "/avatars/";

struct HandPick {
  int landmark;  // iBUG index
  uint32_t vertex;
};
constexpr int kHeadMesh = 2;
const std::vector<HandPick> kRpmPicks = {{36, 1634}, {39, 1620}, {42, 1588}, {45, 1633},
                                         {30, 1150}, {48, 554},  {54, 555},  {8, 152}};
const std::vector<HandPick> kFacecapPicks = {{36, 1205}, {39, 1255}, {42, 1758}, {45, 1743},
                                             {30, 1331}, {48, 1442}, {54, 1550}, {8, 639}};

float distance(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

const avatar::AvatarModel& loaded(const std::string& file) {
  static std::map<std::string, avatar::AvatarModel> cache;
  if (!cache.count(file)) {
    auto m = avatar::loadGltf(kAvatars + file);
    EXPECT_TRUE(m) << m.error().message;
    cache[file] = m ? std::move(*m) : avatar::AvatarModel{};
  }
  return cache[file];
}

class LandmarkFinder : public testing::GlTest {
 protected:
  void expectNearHandPicks(const std::string& file, const std::vector<HandPick>& picks) {
    const avatar::AvatarModel& model = loaded(file);
    ASSERT_GT(model.meshes.size(), static_cast<size_t>(kHeadMesh));
    const auto start = std::chrono::steady_clock::now();
    auto found = findLandmarks(model);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(found) << found.error().message;
    ASSERT_EQ(found->landmarks.size(), 68u);
    auto hand = [&](int landmark) {
      for (const HandPick& p : picks)
        if (p.landmark == landmark) return model.worldPosition({kHeadMesh, 0, p.vertex});
      ADD_FAILURE() << "no hand pick " << landmark;
      return std::array<float, 3>{};
    };
    auto mid = [](std::array<float, 3> a, std::array<float, 3> b) {
      return std::array<float, 3>{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
    };
    const float iod = distance(mid(hand(36), hand(39)), mid(hand(42), hand(45)));
    ASSERT_GT(iod, 0);
    double sum = 0, worst = 0;
    std::string report;
    for (const HandPick& p : picks) {
      const avatar::VertexRef& v = found->landmarks[static_cast<size_t>(p.landmark)];
      const double e = distance(model.worldPosition(v), hand(p.landmark)) / iod;
      EXPECT_LE(e, 0.15) << file << ": landmark " << p.landmark << " found at vertex " << v.mesh
                         << "/" << v.primitive << "/" << v.vertex << ", hand-picked " << p.vertex;
      sum += e;
      worst = std::max(worst, e);
      char item[48];
      std::snprintf(item, sizeof item, " %d:%.3f", p.landmark, e);
      report += item;
    }
    const double mean = sum / static_cast<double>(picks.size());
    EXPECT_LE(mean, 0.08) << file;
    std::printf("%s: error / IOD mean %.3f, max %.3f (%s ), found in %.2f s\n", file.c_str(), mean,
                worst, report.c_str(), seconds);
    // Landmarks sit on the skin mesh, not the eyes or the teeth.
    for (const avatar::VertexRef& v : found->landmarks) EXPECT_EQ(v.mesh, kHeadMesh) << file;
  }
};

TEST_F(LandmarkFinder, RpmWithinTheStatedErrorOfHandPickedVertices) {
  ASSERT_EQ(loaded("rpm_brunette_arkit.glb").meshes.at(kHeadMesh).name, "Wolf3D_Head");
  expectNearHandPicks("rpm_brunette_arkit.glb", kRpmPicks);
}

TEST_F(LandmarkFinder, FacecapWithinTheStatedErrorOfHandPickedVertices) {
  expectNearHandPicks("facecap_meshopt.glb", kFacecapPicks);
}

TEST_F(LandmarkFinder, SkinMeshesLeaveOutEyesAndTeeth) {
  const avatar::AvatarModel& rpm = loaded("rpm_brunette_arkit.glb");
  std::vector<std::string> names;
  for (int m : skinMeshes(rpm)) names.push_back(rpm.meshes[m].name);
  EXPECT_EQ(names, std::vector<std::string>{"Wolf3D_Head"});
}

TEST_F(LandmarkFinder, RobotHasNoHumanFaceAClearMessageAndTheModelKeepsNoLandmarks) {
  avatar::AvatarModel robot = loaded("robot_expressive_cc0.glb");
  avatar::CorrespondenceOptions options;
  options.cacheDir = std::string(MIMIC_TEST_TMP) + "/landmark_cache_robot";
  fs::remove_all(options.cacheDir);
  auto resolved = avatar::resolveLandmarks(robot, options, glLandmarkFinder());
  ASSERT_TRUE(resolved)
      << resolved.error().message;  // not an error: the driver keeps its fallbacks
  EXPECT_EQ(resolved->source, avatar::LandmarkSource::kNone);
  EXPECT_TRUE(resolved->rendered);
  EXPECT_EQ(resolved->message,
            "robot_expressive_cc0.glb: the 68-point face detector finds no face on a frontal "
            "render of the avatar (a face that is not human-like, or not facing +Z), so its "
            "landmark vertices cannot be found automatically; give them in a sidecar file "
            "(robot_expressive_cc0.landmarks.json)");
  EXPECT_TRUE(robot.landmarks.empty());
  // Remembered: the next load says the same without rendering.
  auto again = avatar::resolveLandmarks(robot, options, glLandmarkFinder());
  ASSERT_TRUE(again);
  EXPECT_EQ(again->source, avatar::LandmarkSource::kNone);
  EXPECT_FALSE(again->rendered);
  EXPECT_EQ(again->message.rfind(resolved->message + " (found earlier: ", 0), 0u) << again->message;
  EXPECT_TRUE(robot.landmarks.empty());
}

using mimic::testing::copyAvatar;

std::vector<avatar::VertexRef> handLandmarks() {
  std::vector<avatar::VertexRef> v;
  for (uint32_t i = 0; i < 68; ++i) v.push_back({kHeadMesh, 0, 100 + i});
  return v;
}

bool same(const std::vector<avatar::VertexRef>& a, const std::vector<avatar::VertexRef>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].mesh != b[i].mesh || a[i].primitive != b[i].primitive || a[i].vertex != b[i].vertex)
      return false;
  return true;
}

TEST(AvatarCorrespondence, CacheIsReadOnTheSecondLoadRenewedForAnEditedFileAndACorruptOne) {
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/correspondence_cache";
  fs::remove_all(dir);  // no cache left by an earlier run
  const std::string avatarPath =
      copyAvatar(kAvatars + "facecap_meshopt.glb", dir + "/avatar", "face.glb");
  avatar::CorrespondenceOptions options;
  options.cacheDir = dir + "/cache";
  avatar::AvatarModel model = loaded("facecap_meshopt.glb");
  model.sourcePath = avatarPath;

  auto first = avatar::resolveLandmarks(model, options, glLandmarkFinder());
  ASSERT_TRUE(first) << first.error().message;
  ASSERT_EQ(first->source, avatar::LandmarkSource::kDetected) << first->message;
  EXPECT_TRUE(first->rendered);
  const std::vector<avatar::VertexRef> found = model.landmarks;
  const std::string cachePath = first->path;
  EXPECT_EQ(cachePath, avatar::landmarkCachePath(
                           options.cacheDir, *avatar::hashFileContent(avatarPath), kFinderVersion));
  ASSERT_TRUE(fs::exists(cachePath));
  EXPECT_FALSE(fs::exists(cachePath + ".partial"));

  // Second load: from the cache, no render.
  model.landmarks.clear();
  auto second = avatar::resolveLandmarks(model, options, glLandmarkFinder());
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_EQ(second->source, avatar::LandmarkSource::kCache);
  EXPECT_FALSE(second->rendered);
  EXPECT_EQ(second->path, cachePath);
  EXPECT_TRUE(same(model.landmarks, found));
  EXPECT_TRUE(second->warnings.empty());

  // An edited avatar file (other bytes, so another hash) is solved again, in its own entry.
  { std::ofstream(avatarPath, std::ios::app) << ' '; }
  model.landmarks.clear();
  auto edited = avatar::resolveLandmarks(model, options, glLandmarkFinder());
  ASSERT_TRUE(edited) << edited.error().message;
  EXPECT_EQ(edited->source, avatar::LandmarkSource::kDetected);
  EXPECT_TRUE(edited->rendered);
  EXPECT_NE(edited->path, cachePath);
  EXPECT_TRUE(fs::exists(edited->path));

  // A corrupt cache is ignored with a warning, solved again and rewritten.
  {
    std::ofstream(edited->path, std::ios::trunc)
        << "{\"format\": \"mimic.avatar_landmarks\", \"vers";
  }
  model.landmarks.clear();
  auto corrupt = avatar::resolveLandmarks(model, options, glLandmarkFinder());
  ASSERT_TRUE(corrupt) << corrupt.error().message;
  EXPECT_EQ(corrupt->source, avatar::LandmarkSource::kDetected);
  EXPECT_TRUE(corrupt->rendered);
  ASSERT_EQ(corrupt->warnings.size(), 1u);
  EXPECT_EQ(corrupt->warnings[0].rfind("ignoring the landmark cache " + edited->path + " (" +
                                           edited->path + ": not valid JSON (",
                                       0),
            0u)
      << corrupt->warnings[0];
  EXPECT_TRUE(same(model.landmarks, found));
  model.landmarks.clear();
  auto again = avatar::resolveLandmarks(model, options, glLandmarkFinder());
  ASSERT_TRUE(again);
  EXPECT_EQ(again->source, avatar::LandmarkSource::kCache) << "the corrupt entry was rewritten";

  // A cache entry that names another avatar's hash (copied by hand) is not trusted either.
  avatar::LandmarkFile wrong{handLandmarks(), "fnv1a64:0000000000000000", "detected"};
  ASSERT_TRUE(avatar::writeLandmarkFile(edited->path, wrong, model));
  model.landmarks.clear();
  auto mismatch = avatar::resolveLandmarks(model, options, glLandmarkFinder());
  ASSERT_TRUE(mismatch);
  EXPECT_EQ(mismatch->source, avatar::LandmarkSource::kDetected);
  ASSERT_EQ(mismatch->warnings.size(), 1u);
  EXPECT_NE(
      mismatch->warnings[0].find("it is for another avatar file, hash fnv1a64:0000000000000000"),
      std::string::npos)
      << mismatch->warnings[0];
}

}  // namespace
}  // namespace mimic::render
