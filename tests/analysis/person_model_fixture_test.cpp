// Old person model files keep loading (issue 13, item 5): tests/fixtures/person_model_v3.mimicpm
// is a tiny model written by the version-3 writer (the format before the 2.5D fitter's v4) from
// the values set in tinyModel() below. Loading it must give those values back, so a change of
// writer and reader together cannot silently break the files users already have.
// The fixture is never rewritten by the current writer: MIMIC_WRITE_FIXTURES=1 writes it only
// while the writer is still version 3 (it was made that way, on the commit that added it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "analysis/person_model/person_model.h"

namespace mimic::analysis {
namespace {

const std::string kFixture = std::string(MIMIC_SOURCE_DIR) + "/tests/fixtures/person_model_v3.mimicpm";
constexpr uint32_t kFixtureVersion = 3;
const char* kDynamicsText = R"({"format":"mimic-dynamics","version":1,"note":"fixture"})";

Eigen::MatrixXf matrix(int rows, int cols, std::initializer_list<float> colMajor) {
  Eigen::MatrixXf m(rows, cols);
  std::copy(colMajor.begin(), colMajor.end(), m.data());
  return m;
}
Eigen::VectorXf vector(std::initializer_list<float> v) {
  Eigen::VectorXf m(static_cast<int>(v.size()));
  std::copy(v.begin(), v.end(), m.data());
  return m;
}

// A consistent, tiny model: 2 appearance modes, 3 corpus frames, 2 directions. Landmark i of the
// shape mean is (0.5 i, -0.25 i).
PersonModel tinyModel() {
  PersonModel m;
  m.sourceVideo = "synthetic_v3.mp4";
  m.framesRead = 5;
  m.corpusSeq = {0, 2, 4};
  AamModelData& a = m.aam;
  a.shape.mean.resize(136);
  for (int i = 0; i < 68; ++i) {
    a.shape.mean[2 * i] = 0.5f * i;
    a.shape.mean[2 * i + 1] = -0.25f * i;
  }
  a.shape.modes = Eigen::MatrixXf::Zero(136, 1);
  a.shape.modes(0, 0) = 1;
  a.shape.variances = vector({4});
  a.shape.totalVariance = 5;
  a.texture.mean = vector({0.1f, 0.2f, 0.3f});
  a.texture.modes = matrix(3, 1, {1, 0, 0});
  a.texture.variances = vector({2});
  a.texture.totalVariance = 3;
  a.appearance.mean = vector({0, 0});
  a.appearance.modes = matrix(2, 2, {1, 0, 0, 1});
  a.appearance.variances = vector({1.5f, 0.5f});
  a.appearance.totalVariance = 2;
  a.shapeWeight = 2.5f;
  a.triangles = {{0, 1, 2}, {2, 3, 4}};
  a.frameSize = {64, 80};
  a.frameScale = 0.75f;
  a.frameOffset = {3.5f, -1.25f};
  a.intensityMean = 120;
  a.intensityStd = 35;
  a.numTrainingSamples = 3;
  m.corpus = matrix(2, 3, {0, 0, 1, 0.5f, -1, 2});
  DominantDirections& d = m.directions;
  d.neutralIndex = 0;
  d.neutral = vector({0, 0});
  d.directions = matrix(2, 2, {1, 0.5f, -1, 2});
  d.weights = vector({0.6f, 0.4f});
  d.representative = {1, 2};
  d.hullVertices = {0, 1, 2};
  SimplexFanData& f = m.manifold;
  f.dimension = 2;
  f.neutral = vector({0, 0});
  f.directions = d.directions;
  f.simplices = Eigen::MatrixXi(2, 1);
  f.simplices << 0, 1;
  f.embedding = matrix(2, 2, {1, 0, -1, 0});
  f.cyclicOrder = {0, 1};
  f.embeddingCost = 3.25;
  m.dimensionality = {{1, true, "", 2, 0.125, 0.25}, {2, false, "too few directions", 0, 0, 0}};
  m.reducedDatabase.frames = {0, 1};
  m.reducedDatabase.steps = {{0, 0.5, 1.0}, {1, 0.25, 0.5}};
  m.controlMap.centres = matrix(2, 2, {1, 0, -1, 0});
  m.controlMap.weights = matrix(2, 2, {0.1f, 0.2f, 0.3f, 0.4f});
  m.controlMap.affine = matrix(2, 3, {0, 0, 1, 0.5f, -1, 2});
  m.controlMap.lambda = 0.01f;
  m.labels = {"smile", "surprise"};
  m.poseToAppearance = matrix(2, 2, {0.1f, 0, 0, 0.2f});
  m.poseMean = {1.5f, -2};
  m.motionDynamics = kDynamicsText;
  return m;
}

TEST(PersonModelFixture, Version3FileLoadsWithTheValuesItWasWrittenFrom) {
  if (const char* w = std::getenv("MIMIC_WRITE_FIXTURES"); w && std::string(w) == "1") {
    ASSERT_EQ(kPersonModelVersion, kFixtureVersion) << "the fixture is an old-format file: "
                                                       "only a version-3 writer may write it";
    ASSERT_TRUE(savePersonModel(tinyModel(), kFixture).has_value());
  }
  // The header, read by hand: magic, version 3, payload size, and the first payload field
  // (u64 length + bytes of the source video name).
  std::ifstream in(kFixture, std::ios::binary);
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
  ASSERT_GT(bytes.size(), 24u + 8 + 16) << kFixture;
  EXPECT_EQ(std::memcmp(bytes.data(), "MIMICPM\0", 8), 0);
  uint32_t version;
  uint64_t payload, nameLength;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&payload, bytes.data() + 12, 8);
  std::memcpy(&nameLength, bytes.data() + 24, 8);
  EXPECT_EQ(version, kFixtureVersion);
  EXPECT_EQ(payload, bytes.size() - 24);
  EXPECT_EQ(nameLength, 16u);
  EXPECT_EQ(std::string(bytes.data() + 32, 16), "synthetic_v3.mp4");

  auto loaded = loadPersonModel(kFixture);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const PersonModel& m = *loaded;
  const PersonModel t = tinyModel();
  EXPECT_EQ(m.sourceVideo, t.sourceVideo);
  EXPECT_EQ(m.framesRead, 5);
  EXPECT_EQ(m.corpusSeq, t.corpusSeq);
  const AamModelData& a = m.aam;
  EXPECT_EQ(a.shape.mean, t.aam.shape.mean);
  EXPECT_EQ(a.shape.mean[2 * 67], 33.5f);  // landmark 67 at (0.5 * 67, -0.25 * 67)
  EXPECT_EQ(a.shape.mean[2 * 67 + 1], -16.75f);
  EXPECT_EQ(a.shape.modes, t.aam.shape.modes);
  EXPECT_EQ(a.shape.variances, t.aam.shape.variances);
  EXPECT_EQ(a.shape.totalVariance, 5);
  EXPECT_EQ(a.texture.mean, t.aam.texture.mean);
  EXPECT_EQ(a.texture.modes, t.aam.texture.modes);
  EXPECT_EQ(a.texture.totalVariance, 3);
  EXPECT_EQ(a.appearance.modes, t.aam.appearance.modes);
  EXPECT_EQ(a.appearance.variances, t.aam.appearance.variances);
  EXPECT_EQ(a.shapeWeight, 2.5f);
  ASSERT_EQ(a.triangles.size(), 2u);
  EXPECT_EQ(a.triangles[1], (std::array<int, 3>{2, 3, 4}));
  EXPECT_EQ(a.frameSize, cv::Size(64, 80));
  EXPECT_EQ(a.frameScale, 0.75f);
  EXPECT_EQ(a.frameOffset, cv::Point2f(3.5f, -1.25f));
  EXPECT_EQ(a.intensityMean, 120);
  EXPECT_EQ(a.intensityStd, 35);
  EXPECT_EQ(a.numTrainingSamples, 3);
  EXPECT_EQ(m.corpus, t.corpus);
  EXPECT_EQ(m.corpus(1, 2), 2.0f);
  EXPECT_EQ(m.directions.neutralIndex, 0);
  EXPECT_EQ(m.directions.directions, t.directions.directions);
  EXPECT_EQ(m.directions.weights, t.directions.weights);
  EXPECT_EQ(m.directions.representative, t.directions.representative);
  EXPECT_EQ(m.directions.hullVertices, t.directions.hullVertices);
  EXPECT_EQ(m.manifold.dimension, 2);
  EXPECT_EQ(m.manifold.simplices, t.manifold.simplices);
  EXPECT_EQ(m.manifold.embedding, t.manifold.embedding);
  EXPECT_EQ(m.manifold.cyclicOrder, t.manifold.cyclicOrder);
  EXPECT_EQ(m.manifold.embeddingCost, 3.25);
  ASSERT_EQ(m.dimensionality.size(), 2u);
  EXPECT_TRUE(m.dimensionality[0].available);
  EXPECT_EQ(m.dimensionality[0].numSimplices, 2);
  EXPECT_EQ(m.dimensionality[0].p98Error, 0.25);
  EXPECT_FALSE(m.dimensionality[1].available);
  EXPECT_EQ(m.dimensionality[1].reason, "too few directions");
  EXPECT_EQ(m.reducedDatabase.frames, t.reducedDatabase.frames);
  ASSERT_EQ(m.reducedDatabase.steps.size(), 2u);
  EXPECT_EQ(m.reducedDatabase.steps[1].addedFrame, 1);
  EXPECT_EQ(m.reducedDatabase.steps[1].meanError, 0.25);
  EXPECT_EQ(m.reducedDatabase.steps[1].maxError, 0.5);
  EXPECT_EQ(m.controlMap.centres, t.controlMap.centres);
  EXPECT_EQ(m.controlMap.weights, t.controlMap.weights);
  EXPECT_EQ(m.controlMap.affine, t.controlMap.affine);
  EXPECT_EQ(m.controlMap.lambda, 0.01f);
  EXPECT_EQ(m.labels, t.labels);
  EXPECT_EQ(m.poseToAppearance, t.poseToAppearance);
  EXPECT_EQ(m.poseMean, Eigen::Vector2f(1.5f, -2));
  EXPECT_EQ(m.motionDynamics, kDynamicsText);
}


// The fuzzer's version-4 seed (fuzz/corpus/fuzz_person_model/person_model_v4.mimicpm): the tiny
// model with the 2.5D parts version 4 added (a 3D shape model of the 68 points, the fitter's
// gate and residual median, pose-free), so fuzz_person_model starts from a file that reaches the
// v4 reader's 3D-shape code. MIMIC_WRITE_FIXTURES=1 writes it with the current writer (it is a
// seed, not a compatibility fixture: rewritten when the format moves on); otherwise it must load
// as a version-4 model with those parts.
PersonModel tinyModelV4() {
  PersonModel m = tinyModel();
  m.sourceVideo = "synthetic_v4.mp4";
  m.shape3d.mean.resize(204);
  for (int i = 0; i < 204; ++i) m.shape3d.mean[i] = 0.01f * static_cast<float>(i % 68) - 0.3f;
  m.shape3d.modes = Eigen::MatrixXf::Zero(204, 2);
  m.shape3d.modes(0, 0) = 1;
  m.shape3d.modes(2, 1) = 1;
  m.shape3d.variances = vector({2.f, 1.f});
  m.poseFree = true;
  m.fitGate = 0.3f;
  m.fitResidualMedian = 0.1f;
  return m;
}

TEST(PersonModelFixture, Version4FuzzSeedLoadsWithItsShapeModel) {
  const std::string seed =
      std::string(MIMIC_SOURCE_DIR) + "/fuzz/corpus/fuzz_person_model/person_model_v4.mimicpm";
  if (const char* w = std::getenv("MIMIC_WRITE_FIXTURES"); w && std::string(w) == "1")
    ASSERT_TRUE(savePersonModel(tinyModelV4(), seed).has_value());
  std::ifstream in(seed, std::ios::binary);
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
  ASSERT_GT(bytes.size(), 24u) << seed;
  uint32_t version;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, 4u);
  auto loaded = loadPersonModel(seed);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const PersonModel want = tinyModelV4();
  ASSERT_TRUE(loaded->hasShapeModel());
  EXPECT_TRUE(loaded->shape3d.mean.isApprox(want.shape3d.mean));
  EXPECT_TRUE(loaded->shape3d.modes.isApprox(want.shape3d.modes));
  EXPECT_TRUE(loaded->shape3d.variances.isApprox(want.shape3d.variances));
  EXPECT_TRUE(loaded->poseFree);
  EXPECT_FLOAT_EQ(loaded->fitGate, 0.3f);
  EXPECT_FLOAT_EQ(loaded->fitResidualMedian, 0.1f);
  EXPECT_EQ(loaded->sourceVideo, "synthetic_v4.mp4");
}

}  // namespace
}  // namespace mimic::analysis
