// Person calibration on a real recording, and the person model file format.
#include "analysis/person_model/person_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "analysis/fitting/face_template_3d.h"
#include "analysis/person_model/calibration.h"
#include "capture/video_file_source.h"

namespace mimic::analysis {
namespace {

core::Result<PersonModel> calibrateVideo(const std::string& path, const CalibrationOptions& options,
                                         CalibrationStats* stats) {
  auto source = capture::VideoFileSource::open(path, capture::Pacing::kFast);
  if (!source) return std::unexpected(source.error());
  return calibratePerson(**source, path, core::TrackerConfig{}, options, stats);
}

const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/lp_d18_mouth_laugh.mp4";

std::string tmpPath(const std::string& name) {
  return std::string(MIMIC_TEST_TMP) + "/person_model_" + name;
}

std::vector<char> readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeAll(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

class PersonCalibrationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    CalibrationOptions options;
    options.progress = false;
    auto m = calibrateVideo(kVideo, options, &stats_);
    ASSERT_TRUE(m.has_value()) << m.error().message;
    model_ = new PersonModel(std::move(*m));
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static PersonModel* model_;
  static CalibrationStats stats_;
};
PersonModel* PersonCalibrationTest::model_ = nullptr;
CalibrationStats PersonCalibrationTest::stats_;

TEST_F(PersonCalibrationTest, RealRecordingGivesASaneModel) {
  ASSERT_NE(model_, nullptr);
  const PersonModel& m = *model_;
  EXPECT_EQ(stats_.framesRead, 216);
  EXPECT_GT(m.corpus.cols(), 100);
  const int na = m.aam.appearance.numModes();
  EXPECT_GE(na, 3);
  EXPECT_LE(na, 80);
  EXPECT_EQ(m.corpus.rows(), na);
  EXPECT_GE(m.directions.numDirections(), 3);
  EXPECT_EQ(m.labels.size(), static_cast<size_t>(m.directions.numDirections()));
  EXPECT_EQ(m.manifold.dimension, 2);
  ASSERT_GE(m.dimensionality.size(), 3u);
  for (int d = 0; d < 3; ++d) {
    ASSERT_TRUE(m.dimensionality[d].available) << m.dimensionality[d].reason;
    EXPECT_EQ(m.dimensionality[d].dimension, d + 1);
  }
  EXPECT_LE(m.dimensionality[1].meanError, m.dimensionality[0].meanError + 1e-9);
  EXPECT_LE(m.dimensionality[2].meanError, m.dimensionality[1].meanError + 1e-9);
  ASSERT_FALSE(m.reducedDatabase.frames.empty());
  EXPECT_LE(m.reducedDatabase.frames.size(), 35u);
  EXPECT_EQ(m.reducedDatabase.frames[0], m.directions.neutralIndex);
  EXPECT_EQ(m.controlMap.centres.rows(), 2);
}

TEST_F(PersonCalibrationTest, SavedModelRoundTripsToIdenticalProjections) {
  ASSERT_NE(model_, nullptr);
  const std::string path = tmpPath("roundtrip.bin");
  ASSERT_TRUE(savePersonModel(*model_, path).has_value());
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  auto loaded = loadPersonModel(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const PersonModel& a = *model_;
  const PersonModel& b = *loaded;
  EXPECT_EQ(b.sourceVideo, a.sourceVideo);
  EXPECT_EQ(b.corpusSeq, a.corpusSeq);
  EXPECT_EQ(b.corpus, a.corpus);
  EXPECT_EQ(b.labels, a.labels);
  EXPECT_EQ(b.reducedDatabase.frames, a.reducedDatabase.frames);
  EXPECT_EQ(b.directions.directions, a.directions.directions);
  ASSERT_EQ(b.dimensionality.size(), a.dimensionality.size());
  for (size_t i = 0; i < a.dimensionality.size(); ++i)
    EXPECT_EQ(b.dimensionality[i].meanError, a.dimensionality[i].meanError);

  // The rebuilt AAM projects an image exactly as the original, and so does the manifold.
  const AamModel aamA(a.aam), aamB(b.aam);
  const Eigen::VectorXf c = a.corpus.col(a.directions.representative[0]);
  const cv::Size size(160, 160);
  const cv::Mat face = aamA.renderFace(c, size);
  const Shape68 shape = aamA.renderedShape(c, size);
  EXPECT_EQ(aamA.project(face, shape), aamB.project(face, shape));
  const ExpressionManifold manA(a.manifold), manB(b.manifold);
  for (int i = 0; i < a.corpus.cols(); i += 7) {
    const ManifoldProjection pa = manA.project(a.corpus.col(i));
    const ManifoldProjection pb = manB.project(b.corpus.col(i));
    EXPECT_EQ(pa.point, pb.point);
    EXPECT_EQ(pa.simplex, pb.simplex);
  }
  const ThinPlateSpline tpsA(a.controlMap), tpsB(b.controlMap);
  EXPECT_EQ(tpsA.evaluate(Eigen::Vector2f(0.3f, -0.2f)), tpsB.evaluate(Eigen::Vector2f(0.3f, -0.2f)));
}

TEST_F(PersonCalibrationTest, DamagedFilesAreRejectedWithTheirReason) {
  ASSERT_NE(model_, nullptr);
  const std::string good = tmpPath("good.bin");
  ASSERT_TRUE(savePersonModel(*model_, good).has_value());
  const std::vector<char> bytes = readAll(good);
  ASSERT_GT(bytes.size(), 1000u);
  const std::string payloadSize = std::to_string(bytes.size() - 24);

  const std::string truncated = tmpPath("truncated.bin");
  writeAll(truncated, std::vector<char>(bytes.begin(), bytes.end() - 100));
  EXPECT_EQ(loadPersonModel(truncated).error().message,
            truncated + ": truncated (header says " + payloadSize + " payload bytes, file has " +
                std::to_string(bytes.size() - 124) + ")");

  std::vector<char> flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x5a;
  const std::string corrupt = tmpPath("corrupt.bin");
  writeAll(corrupt, flipped);
  EXPECT_EQ(loadPersonModel(corrupt).error().message, corrupt + ": corrupt (checksum mismatch)");

  std::vector<char> version = bytes;
  version[8] = 7;
  const std::string wrongVersion = tmpPath("version.bin");
  writeAll(wrongVersion, version);
  EXPECT_EQ(loadPersonModel(wrongVersion).error().message,
            wrongVersion + ": unsupported person model version 7 (expected 2 to 4)");

  const std::string notModel = tmpPath("notmodel.bin");
  writeAll(notModel, {'h', 'e', 'l', 'l', 'o'});
  EXPECT_EQ(loadPersonModel(notModel).error().message,
            notModel + ": not a person model (bad magic)");

  const std::string missing = tmpPath("missing.bin");
  std::filesystem::remove(missing);
  EXPECT_EQ(loadPersonModel(missing).error().message, missing + ": no such file");
}

TEST_F(PersonCalibrationTest, MotionDynamicsRoundTripAndVersion2FilesStillLoad) {
  ASSERT_NE(model_, nullptr);
  PersonModel withDynamics = *model_;
  withDynamics.motionDynamics = R"({"format":"mimic-dynamics","note":"any text"})";
  const std::string path = tmpPath("dynamics.bin");
  ASSERT_TRUE(savePersonModel(withDynamics, path).has_value());
  auto loaded = loadPersonModel(path);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->motionDynamics, withDynamics.motionDynamics);

  // Older files are this writer's file cut short, with their version and checksum: version 3
  // lacks the 2.5D fields at the end (here empty: three 16-byte empty-matrix headers, the
  // pose-free flag and two floats), version 2 also the dynamics string before them (u64 length 0).
  PersonModel without = *model_;
  without.motionDynamics.clear();
  without.shape3d = {};
  without.poseFree = false;
  const std::string v4 = tmpPath("v4.bin");
  ASSERT_TRUE(savePersonModel(without, v4).has_value());
  const std::vector<char> current = readAll(v4);
  for (const uint32_t version : {3u, 2u}) {
    std::vector<char> bytes = current;
    bytes.resize(bytes.size() - (3 * 16 + 1 + 2 * 4) - (version == 2 ? 8 : 0));
    const uint64_t size = bytes.size() - 24;
    const uint32_t checksum = fnv1a32(bytes.data() + 24, size);
    std::memcpy(bytes.data() + 8, &version, 4);
    std::memcpy(bytes.data() + 12, &size, 8);
    std::memcpy(bytes.data() + 20, &checksum, 4);
    const std::string path = tmpPath("v" + std::to_string(version) + ".bin");
    writeAll(path, bytes);
    auto old = loadPersonModel(path);
    ASSERT_TRUE(old.has_value()) << old.error().message;
    EXPECT_TRUE(old->motionDynamics.empty());
    EXPECT_FALSE(old->hasShapeModel()) << "version " << version;
    EXPECT_FALSE(old->poseFree);
    EXPECT_EQ(old->corpus, model_->corpus);
    EXPECT_EQ(old->poseMean, model_->poseMean);
  }
}

// Landmarks of the pose template rotated by yaw (about y) and pitch (about x), orthographic.
Shape68 templateFace(float yawDeg, float pitchDeg) {
  struct P { int i; float x, y, z; };
  const P pts[] = {{30, 0, 0, 0},       {8, 0, 330, -65},    {36, -225, -170, -135},
                   {45, 225, -170, -135}, {48, -150, 150, -125}, {54, 150, 150, -125}};
  const float y = yawDeg * 3.14159265f / 180.f, p = pitchDeg * 3.14159265f / 180.f;
  Shape68 lm = zeroShape68();
  for (const P& q : pts) {
    const float x1 = std::cos(y) * q.x + std::sin(y) * q.z;
    const float z1 = -std::sin(y) * q.x + std::cos(y) * q.z;
    const float y2 = std::cos(p) * q.y - std::sin(p) * z1;
    lm[q.i] = toVector2d(cv::Point2f(180.f + 0.3f * x1, 140.f + 0.3f * y2));
  }
  return lm;
}

// The six-point fit kept for the pose component of older models. Its angles have the opposite
// signs of the renderer convention (head_pose.h): the face turned so that the nose moves to the
// image right (renderer yaw > 0) reads yaw < 0; tilted up (nose moves up, renderer pitch < 0)
// reads pitch > 0.
TEST(LegacyHeadPoseTest, RecoversYawAndPitchOfTheTemplateWithItsSigns) {
  EXPECT_NEAR(legacyYawPitch(templateFace(0, 0)).x(), 0.f, 0.5f);
  EXPECT_NEAR(legacyYawPitch(templateFace(0, 0)).y(), 0.f, 0.5f);
  EXPECT_NEAR(legacyYawPitch(templateFace(25, 0)).x(), -25.f, 1.f);
  EXPECT_NEAR(legacyYawPitch(templateFace(25, 0)).y(), 0.f, 1.f);
  EXPECT_NEAR(legacyYawPitch(templateFace(0, 18)).y(), 18.f, 1.f);
  auto x = [](const Shape68& s, int i) { return toPoint2f(s[i]).x; };
  const Shape68 turned = templateFace(25, 0), front = templateFace(0, 0);
  EXPECT_GT(x(turned, 30) - 0.5f * (x(turned, 36) + x(turned, 45)),
            x(front, 30) - 0.5f * (x(front, 36) + x(front, 45)))
      << "the nose moves to the image right";
}

}  // namespace
}  // namespace mimic::analysis
