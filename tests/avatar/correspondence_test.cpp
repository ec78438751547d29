// The correspondence policy (avatar/retarget/correspondence.h) with a fake finder, no GL: the
// order of the routes (file > sidecar > cache > finder), the cache (written atomically, read
// back without calling the finder, keyed by the file's bytes and the finder's version; a
// corrupt entry or one naming another hash ignored with a warning and replaced), the .noface
// marker, and the cases without an automatic route. The real GL finder through this policy is
// in tests/render/landmark_finder_test.cpp (label gl).
#include "avatar/retarget/correspondence.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "avatar/model/gltf_loader.h"
#include "avatar/model/landmark_file.h"
#include "avatar_files.h"
#include "core/atomic_file.h"

namespace mimic::avatar {
namespace {

namespace fs = std::filesystem;
const std::string kAvatars = std::string(MIMIC_SHARED_DIR) + "/avatars/";
constexpr int kHeadMesh = 2;  // Wolf3D_Head on the RPM avatar
const std::string kNoFace =
    "face.glb: the 68-point face detector finds no face on a frontal render of the avatar";

const AvatarModel& loaded(const std::string& file) {
  static std::map<std::string, AvatarModel> cache;
  if (!cache.count(file)) {
    auto m = loadGltf(kAvatars + file);
    EXPECT_TRUE(m) << m.error().message;
    cache[file] = m ? std::move(*m) : AvatarModel{};
  }
  return cache[file];
}

using mimic::testing::copyAvatar;

std::vector<VertexRef> handLandmarks(uint32_t first = 100) {
  std::vector<VertexRef> v;
  for (uint32_t i = 0; i < 68; ++i) v.push_back({kHeadMesh, 0, first + i});
  return v;
}

bool same(const std::vector<VertexRef>& a, const std::vector<VertexRef>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].mesh != b[i].mesh || a[i].primitive != b[i].primitive || a[i].vertex != b[i].vertex)
      return false;
  return true;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Stands in for the render + detector: answers `answer`, or fails with `error`; counts calls.
struct FakeFinder {
  std::vector<VertexRef> answer = handLandmarks();
  std::string error;
  int calls = 0;

  LandmarkFinder finder(int version = 1) {
    return {version, [this](const AvatarModel&) -> core::Result<FoundLandmarks> {
              ++calls;
              if (!error.empty()) return core::fail(error);
              FoundLandmarks found;
              found.landmarks = answer;
              return found;
            }};
  }
};

// The RPM avatar copied to <test tmp>/<test>/avatar/face.glb, its model pointing at the copy,
// and a cache folder of its own.
struct Fixture {
  std::string dir, avatarPath;
  AvatarModel model;
  CorrespondenceOptions options;

  explicit Fixture(const std::string& test)
      : dir(std::string(MIMIC_TEST_TMP) + "/correspondence_policy/" + test) {
    fs::remove_all(dir);
    avatarPath = copyAvatar(kAvatars + "rpm_brunette_arkit.glb", dir + "/avatar", "face.glb");
    model = loaded("rpm_brunette_arkit.glb");
    model.sourcePath = avatarPath;
    options.cacheDir = dir + "/cache";
  }
  std::string cachePath(int version = 1) const {
    return landmarkCachePath(options.cacheDir, *hashFileContent(avatarPath), version);
  }
  core::Result<Correspondence> resolve(FakeFinder& fake, int version = 1) {
    model.landmarks.clear();  // as loaded: landmarks in the model mean "from the file"
    return resolveLandmarks(model, options, fake.finder(version));
  }
};

TEST(AvatarCorrespondencePolicy, FileBeforeSidecarBeforeAutomatic) {
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/correspondence_order";
  fs::remove_all(dir);
  const std::string cacheDir = dir + "/cache";
  FakeFinder fake;
  CorrespondenceOptions options;
  options.cacheDir = cacheDir;
  // 1. The default head records its landmarks: a sidecar beside it is not read.
  const std::string head = copyAvatar(std::string(MIMIC_TEST_TMP) + "/../assets/default_head.glb",
                                      dir + "/head", "head.glb");
  auto headModel = loadGltf(head);
  ASSERT_TRUE(headModel) << headModel.error().message;
  const std::vector<VertexRef> inFile = headModel->landmarks;
  ASSERT_EQ(inFile.size(), 68u);
  std::ofstream(sidecarPathFor(head)) << "not even JSON";
  auto r1 = resolveLandmarks(*headModel, options, fake.finder());
  ASSERT_TRUE(r1) << r1.error().message;
  EXPECT_EQ(r1->source, LandmarkSource::kFile);
  EXPECT_FALSE(r1->rendered);
  EXPECT_EQ(r1->message, "head.glb: landmark vertices from the file (extras mimic_ibug68)");
  EXPECT_TRUE(same(headModel->landmarks, inFile));

  // 2. A sidecar beside a third-party avatar is read instead of finding them.
  const std::string rpm = copyAvatar(kAvatars + "rpm_brunette_arkit.glb", dir + "/rpm", "anna.glb");
  AvatarModel model = loaded("rpm_brunette_arkit.glb");
  model.sourcePath = rpm;
  ASSERT_TRUE(
      writeLandmarkFile(dir + "/rpm/anna.landmarks.json", {handLandmarks(), "", "hand"}, model));
  auto r2 = resolveLandmarks(model, options, fake.finder());
  ASSERT_TRUE(r2) << r2.error().message;
  EXPECT_EQ(r2->source, LandmarkSource::kSidecar);
  EXPECT_EQ(r2->path, dir + "/rpm/anna.landmarks.json");
  EXPECT_EQ(r2->message, "anna.glb: landmark vertices from " + dir + "/rpm/anna.landmarks.json");
  EXPECT_FALSE(r2->rendered);
  EXPECT_TRUE(same(model.landmarks, handLandmarks()));
  EXPECT_FALSE(fs::exists(cacheDir)) << "a sidecar needs no cache";

  // A sidecar given by hand (--avatar-landmarks) is read before the one beside the avatar.
  std::vector<VertexRef> other = handLandmarks();
  other[0].vertex = 7;
  ASSERT_TRUE(writeLandmarkFile(dir + "/given.json", {other, "", "hand"}, model));
  model.landmarks.clear();
  options.sidecarPath = dir + "/given.json";
  auto given = resolveLandmarks(model, options, fake.finder());
  ASSERT_TRUE(given) << given.error().message;
  EXPECT_EQ(given->source, LandmarkSource::kSidecar);
  EXPECT_TRUE(same(model.landmarks, other));
  // A bad sidecar is the user's error, named with its file and entry; a missing given one too.
  other[3].vertex = 999999;
  ASSERT_TRUE(writeLandmarkFile(dir + "/given.json", {other, "", "hand"}, model));
  model.landmarks.clear();  // as loaded: landmarks in the model mean "from the file"
  auto bad = resolveLandmarks(model, options, fake.finder());
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message,
            dir +
                "/given.json: landmarks[3]: vertex 999999 out of range (mesh "
                "Wolf3D_Head primitive 0 has " +
                std::to_string(model.meshes[kHeadMesh].primitives[0].vertexCount()) + " vertices)");
  options.sidecarPath = dir + "/nosuch.json";
  model.landmarks.clear();
  auto missing = resolveLandmarks(model, options, fake.finder());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message, dir + "/nosuch.json: landmark file not found");
  EXPECT_EQ(fake.calls, 0) << "a file or a sidecar needs no finder";

  // 3. Without a sidecar: found automatically.
  options.sidecarPath.clear();
  fs::remove(dir + "/rpm/anna.landmarks.json");
  model.landmarks.clear();
  auto r3 = resolveLandmarks(model, options, fake.finder());
  ASSERT_TRUE(r3) << r3.error().message;
  EXPECT_EQ(r3->source, LandmarkSource::kDetected) << r3->message;
  EXPECT_TRUE(r3->rendered);
  EXPECT_EQ(fake.calls, 1);
  EXPECT_EQ(model.landmarks.size(), 68u);
}

TEST(AvatarCorrespondencePolicy, NoneAsTheSidecarUsesNoLandmarks) {
  Fixture f("none");
  FakeFinder fake;
  f.options.sidecarPath = kNoLandmarks;
  auto r = f.resolve(fake);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->source, LandmarkSource::kNone);
  EXPECT_EQ(r->message, "face.glb: landmark vertices not used (--avatar-landmarks none)");
  EXPECT_TRUE(f.model.landmarks.empty());
  EXPECT_EQ(fake.calls, 0);
}

TEST(AvatarCorrespondencePolicy, CacheIsWrittenAtomicallyAndReadBackWithoutTheFinder) {
  Fixture f("cache");
  FakeFinder fake;
  auto first = f.resolve(fake);
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_EQ(first->source, LandmarkSource::kDetected);
  EXPECT_TRUE(first->rendered);
  EXPECT_EQ(fake.calls, 1);
  EXPECT_TRUE(first->warnings.empty());
  EXPECT_TRUE(same(f.model.landmarks, fake.answer));
  const std::string cachePath = f.cachePath();
  EXPECT_EQ(first->path, cachePath);
  EXPECT_EQ(cachePath.substr(0, f.options.cacheDir.size() + 19),
            f.options.cacheDir + "/landmarks/fnv1a64-");
  EXPECT_EQ(cachePath.substr(cachePath.size() - 8), "-v1.json");
  ASSERT_TRUE(fs::exists(cachePath));
  EXPECT_FALSE(fs::exists(core::partialPathFor(cachePath)));
  EXPECT_EQ(first->message.rfind("face.glb: landmark vertices found automatically on a frontal "
                                 "render (",
                                 0),
            0u)
      << first->message;
  EXPECT_NE(first->message.find(", cached in " + cachePath), std::string::npos) << first->message;
  // The entry: the finder's answer, the avatar's hash, the finder's version.
  auto entry = readLandmarkFile(cachePath, f.model);
  ASSERT_TRUE(entry) << entry.error().message;
  EXPECT_TRUE(same(entry->landmarks, fake.answer));
  EXPECT_EQ(entry->avatarHash, *hashFileContent(f.avatarPath));
  EXPECT_EQ(entry->source, "detected (finder v1)");

  // Second load: from the cache, the finder not called.
  fake.answer = handLandmarks(500);  // a finder called again would be seen
  auto second = f.resolve(fake);
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_EQ(second->source, LandmarkSource::kCache);
  EXPECT_FALSE(second->rendered);
  EXPECT_EQ(fake.calls, 1);
  EXPECT_EQ(second->path, cachePath);
  EXPECT_EQ(
      second->message,
      "face.glb: landmark vertices found automatically earlier, read from the cache " + cachePath);
  EXPECT_TRUE(same(f.model.landmarks, handLandmarks()));
  EXPECT_TRUE(second->warnings.empty());

  // An edited avatar file (other bytes, so another hash) is solved again, in its own entry.
  { std::ofstream(f.avatarPath, std::ios::app) << ' '; }
  auto edited = f.resolve(fake);
  ASSERT_TRUE(edited) << edited.error().message;
  EXPECT_EQ(edited->source, LandmarkSource::kDetected);
  EXPECT_EQ(fake.calls, 2);
  EXPECT_NE(edited->path, cachePath);
  EXPECT_EQ(edited->path, f.cachePath());
  EXPECT_TRUE(fs::exists(cachePath)) << "the old entry is left alone";
}

TEST(AvatarCorrespondencePolicy, CorruptCacheOrAnotherHashIsIgnoredWithAWarningAndReplaced) {
  Fixture f("corrupt");
  FakeFinder fake;
  const std::string cachePath = f.cachePath();
  fs::create_directories(fs::path(cachePath).parent_path());
  { std::ofstream(cachePath) << "{\"format\": \"mimic.avatar_landmarks\", \"vers"; }
  auto corrupt = f.resolve(fake);
  ASSERT_TRUE(corrupt) << corrupt.error().message;
  EXPECT_EQ(corrupt->source, LandmarkSource::kDetected);
  EXPECT_EQ(fake.calls, 1);
  ASSERT_EQ(corrupt->warnings.size(), 1u);
  const std::string& w = corrupt->warnings[0];
  EXPECT_EQ(
      w.rfind("ignoring the landmark cache " + cachePath + " (" + cachePath + ": not valid JSON (",
              0),
      0u)
      << w;
  const std::string tail = "); finding the landmarks again";
  ASSERT_GT(w.size(), tail.size());
  EXPECT_EQ(w.substr(w.size() - tail.size()), tail) << w;
  EXPECT_TRUE(same(f.model.landmarks, fake.answer));
  auto again = f.resolve(fake);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->source, LandmarkSource::kCache) << "the corrupt entry was rewritten";
  EXPECT_EQ(fake.calls, 1);

  // An entry that names another avatar's hash (copied by hand) is not trusted either.
  ASSERT_TRUE(writeLandmarkFile(
      cachePath, {handLandmarks(300), "fnv1a64:0000000000000000", "detected"}, f.model));
  auto mismatch = f.resolve(fake);
  ASSERT_TRUE(mismatch);
  EXPECT_EQ(mismatch->source, LandmarkSource::kDetected);
  EXPECT_EQ(fake.calls, 2);
  ASSERT_EQ(mismatch->warnings.size(), 1u);
  EXPECT_EQ(mismatch->warnings[0],
            "ignoring the landmark cache " + cachePath +
                " (it is for another avatar file, hash fnv1a64:0000000000000000); finding the "
                "landmarks again");
  EXPECT_TRUE(same(f.model.landmarks, fake.answer));
  auto replaced = f.resolve(fake);
  ASSERT_TRUE(replaced);
  EXPECT_EQ(replaced->source, LandmarkSource::kCache);
  EXPECT_TRUE(same(f.model.landmarks, fake.answer));
  EXPECT_EQ(fake.calls, 2);
}

TEST(AvatarCorrespondencePolicy, NoFaceIsRememberedSoTheSecondLoadDoesNotRender) {
  Fixture f("noface");
  FakeFinder fake;
  fake.error = kNoFace;
  auto first = f.resolve(fake);
  ASSERT_TRUE(first) << first.error().message;  // not an error: the driver keeps its fallbacks
  EXPECT_EQ(first->source, LandmarkSource::kNone);
  EXPECT_TRUE(first->rendered);
  EXPECT_EQ(first->message, kNoFace);
  EXPECT_TRUE(f.model.landmarks.empty());
  const std::string json = f.cachePath();
  const std::string marker = json.substr(0, json.size() - 5) + ".noface";
  EXPECT_EQ(first->path, marker);
  EXPECT_EQ(readAll(marker), kNoFace);
  EXPECT_FALSE(fs::exists(json));

  auto again = f.resolve(fake);
  ASSERT_TRUE(again);
  EXPECT_EQ(fake.calls, 1);
  EXPECT_EQ(again->source, LandmarkSource::kNone);
  EXPECT_FALSE(again->rendered);
  EXPECT_EQ(again->path, marker);
  EXPECT_EQ(again->message, kNoFace + " (found earlier: " + marker + ")");
  EXPECT_TRUE(f.model.landmarks.empty());
}

TEST(AvatarCorrespondencePolicy, OtherFinderFailuresAreNotRemembered) {
  Fixture f("nogl");
  FakeFinder fake;
  fake.error =
      "face.glb: no landmark vertices (none in the file, no sidecar), and they cannot be "
      "found automatically without OpenGL: no display";
  for (int call = 1; call <= 2; ++call) {
    auto r = f.resolve(fake);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->source, LandmarkSource::kNone);
    EXPECT_EQ(r->message, fake.error);
    EXPECT_EQ(r->path, "");
    EXPECT_EQ(fake.calls, call);
  }
  EXPECT_FALSE(fs::exists(f.options.cacheDir));
}

TEST(AvatarCorrespondencePolicy, AFinderVersionBumpIgnoresOldCaches) {
  Fixture f("version");
  FakeFinder fake;
  auto v1 = f.resolve(fake, 1);
  ASSERT_TRUE(v1) << v1.error().message;
  EXPECT_EQ(v1->path, f.cachePath(1));
  // A newer finder (other answers): the old entry is not read, the new one has its own file.
  fake.answer = handLandmarks(200);
  auto v2 = f.resolve(fake, 2);
  ASSERT_TRUE(v2) << v2.error().message;
  EXPECT_EQ(v2->source, LandmarkSource::kDetected);
  EXPECT_EQ(fake.calls, 2);
  EXPECT_TRUE(v2->warnings.empty());
  EXPECT_EQ(v2->path, f.cachePath(2));
  EXPECT_EQ(v2->path.substr(v2->path.size() - 8), "-v2.json");
  EXPECT_TRUE(same(f.model.landmarks, handLandmarks(200)));
  EXPECT_EQ(readLandmarkFile(v2->path, f.model)->source, "detected (finder v2)");
  // The old finder still reads its own.
  auto back = f.resolve(fake, 1);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->source, LandmarkSource::kCache);
  EXPECT_TRUE(same(f.model.landmarks, handLandmarks()));
  EXPECT_EQ(fake.calls, 2);
}

TEST(AvatarCorrespondencePolicy, NoAutomaticRouteWithoutDetectOrWithoutAFinder) {
  Fixture f("nodetect");
  FakeFinder fake;
  const std::string expected = "face.glb: no landmark vertices (none in the file, no sidecar " +
                               f.dir + "/avatar/face.landmarks.json)";
  f.options.detect = false;
  auto off = f.resolve(fake);
  ASSERT_TRUE(off) << off.error().message;
  EXPECT_EQ(off->source, LandmarkSource::kNone);
  EXPECT_FALSE(off->rendered);
  EXPECT_EQ(off->message, expected);
  EXPECT_EQ(fake.calls, 0);

  f.options.detect = true;
  f.model.landmarks.clear();
  auto none = resolveLandmarks(f.model, f.options, LandmarkFinder{});
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_EQ(none->source, LandmarkSource::kNone);
  EXPECT_FALSE(none->rendered);
  EXPECT_EQ(none->message, expected);
  EXPECT_TRUE(f.model.landmarks.empty());
  EXPECT_FALSE(fs::exists(f.options.cacheDir)) << "no automatic route, no cache";
}

TEST(AvatarCorrespondencePolicy, ACacheThatCannotBeWrittenIsAWarning) {
  Fixture f("unwritable");
  FakeFinder fake;
  const std::string file = f.dir + "/a_file";
  { std::ofstream(file) << "x"; }
  f.options.cacheDir = file + "/cache";  // under a regular file: no folder can be made
  auto r = f.resolve(fake);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->source, LandmarkSource::kDetected);
  EXPECT_TRUE(same(f.model.landmarks, fake.answer));
  EXPECT_EQ(r->path, "");
  ASSERT_EQ(r->warnings.size(), 1u);
  const std::string tail = " (landmarks not cached)";
  ASSERT_GT(r->warnings[0].size(), tail.size());
  EXPECT_EQ(r->warnings[0].substr(r->warnings[0].size() - tail.size()), tail) << r->warnings[0];
  EXPECT_EQ(r->message.find("cached in"), std::string::npos) << r->message;
}

TEST(AvatarCorrespondencePolicy, DefaultCacheDirFollowsXdg) {
  const char* saved = std::getenv("XDG_CACHE_HOME");
  const std::string keep = saved ? saved : "";
  setenv("XDG_CACHE_HOME", "/tmp/xdg-test", 1);
  EXPECT_EQ(defaultCacheDir(), "/tmp/xdg-test/mimic");
  unsetenv("XDG_CACHE_HOME");
  if (const char* home = std::getenv("HOME")) {
    EXPECT_EQ(defaultCacheDir(), std::string(home) + "/.cache/mimic");
  }
  if (saved) setenv("XDG_CACHE_HOME", keep.c_str(), 1);
  EXPECT_EQ(landmarkCachePath("/c", "fnv1a64:0123456789abcdef", 1),
            "/c/landmarks/fnv1a64-0123456789abcdef-v1.json");
  EXPECT_EQ(landmarkCachePath("/c", "fnv1a64:0123456789abcdef", 7),
            "/c/landmarks/fnv1a64-0123456789abcdef-v7.json");
}

}  // namespace
}  // namespace mimic::avatar
