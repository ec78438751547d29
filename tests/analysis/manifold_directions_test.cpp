// Dominant directions, cyclic order and the dimensionality study on a synthetic corpus with
// known structure (thesis 3.2.1-3.2.3.1).
#include "analysis/manifold/dominant_directions.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "analysis/manifold/convex_hull.h"
#include "analysis/manifold/expression_manifold.h"
#include "analysis/manifold/sphere_mesh.h"

namespace mimic::analysis {
namespace {

constexpr int kDims = 8;
constexpr int kDirections = 6;

struct Corpus {
  Eigen::MatrixXf samples;
  Eigen::MatrixXf planted;  // kDims x 6 unit directions, planted[k] at circle position perm[k]
  Eigen::VectorXf neutral;
  std::vector<int> circlePosition;
};

// Six directions around a circle in a random 2-plane of 8D, each tilted out of the plane
// differently; frames along the rays (intensity 0..1, extreme length 3) plus noise, and a
// resting cluster at the neutral. Directions are listed in shuffled order.
Corpus makeCorpus(unsigned seed, float noise = 0.03f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n01;
  std::uniform_real_distribution<float> u01(0.f, 1.f);
  Eigen::MatrixXf basis(kDims, kDims);
  for (int i = 0; i < kDims; ++i)
    for (int j = 0; j < kDims; ++j) basis(i, j) = n01(rng);
  const Eigen::MatrixXf q = Eigen::HouseholderQR<Eigen::MatrixXf>(basis).householderQ();
  Corpus c;
  c.circlePosition = {2, 5, 0, 3, 1, 4};
  c.planted.resize(kDims, kDirections);
  for (int k = 0; k < kDirections; ++k) {
    const float t = 2.f * M_PI * c.circlePosition[k] / kDirections;
    Eigen::VectorXf v = std::cos(t) * q.col(0) + std::sin(t) * q.col(1) + 0.3f * q.col(2 + k);
    c.planted.col(k) = v.normalized();
  }
  c.neutral = Eigen::VectorXf::Constant(kDims, 0.5f);
  std::vector<Eigen::VectorXf> frames;
  for (int i = 0; i < 300; ++i) frames.push_back(c.neutral);  // resting
  for (int k = 0; k < kDirections; ++k)
    for (int i = 0; i < 150; ++i) frames.push_back(c.neutral + 3.f * u01(rng) * c.planted.col(k));
  c.samples.resize(kDims, static_cast<Eigen::Index>(frames.size()));
  for (size_t i = 0; i < frames.size(); ++i) {
    c.samples.col(i) = frames[i];
    for (int d = 0; d < kDims; ++d) c.samples(d, i) += noise * n01(rng);
  }
  return c;
}

double angleDeg(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.f, 1.f)) * 180.0 / M_PI;
}

// For each found direction, the planted one it matches (within `tolDeg`), or -1.
std::vector<int> match(const DominantDirections& found, const Eigen::MatrixXf& planted, double tolDeg) {
  std::vector<int> m;
  for (int i = 0; i < found.numDirections(); ++i) {
    int best = -1;
    double bestAngle = tolDeg;
    for (int k = 0; k < planted.cols(); ++k) {
      const double a = angleDeg(found.directions.col(i), planted.col(k));
      if (a < bestAngle) bestAngle = a, best = k;
    }
    m.push_back(best);
  }
  return m;
}

void expectPlantedDirections(const DominantDirections& d, const Corpus& c) {
  ASSERT_EQ(d.numDirections(), kDirections);
  const std::vector<int> m = match(d, c.planted, 5.0);
  std::vector<int> sorted = m;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < kDirections; ++k) EXPECT_EQ(sorted[k], k) << "planted direction " << k << " not found";
  // The extreme lies at intensity ~1 (length 3).
  for (int i = 0; i < d.numDirections(); ++i) EXPECT_GT(d.directions.col(i).norm(), 2.5f);
}

TEST(DominantDirections, AutomaticNeutralIsInTheRestingCluster) {
  const Corpus c = makeCorpus(1);
  const int n = chooseNeutral(c.samples);
  EXPECT_LT(n, 300);
  EXPECT_LT((c.samples.col(n) - c.neutral).norm(), 0.15f);
}

TEST(DominantDirections, RandomProjectionsFindThePlantedDirections) {
  const Corpus c = makeCorpus(2);
  auto d = findDominantDirections(c.samples);
  ASSERT_TRUE(d.has_value()) << d.error().message;
  expectPlantedDirections(*d, c);
}

TEST(DominantDirections, QhullFindsThePlantedDirections) {
  const Corpus c = makeCorpus(3);
  DominantDirectionOptions o;
  o.hullMethod = HullMethod::kQhull;
  o.hullDims = 5;  // an exact 8D hull of this corpus takes Qhull ~40 s
  o.minModeWeight = 0.02;
  auto d = findDominantDirections(c.samples, o);
  ASSERT_TRUE(d.has_value()) << d.error().message;
  expectPlantedDirections(*d, c);
}

TEST(DominantDirections, RandomProjectionExtremesAreQhullVertices) {
  const Corpus c = makeCorpus(4);
  const Eigen::MatrixXf centred = (c.samples.colwise() - c.neutral).topRows(5);
  auto hull = convexHull(centred.cast<double>());
  ASSERT_TRUE(hull.has_value()) << hull.error().message;
  const std::vector<int> counts = extremePointCounts(centred, 5000, 9);
  int found = 0;
  for (size_t i = 0; i < counts.size(); ++i)
    if (counts[i] > 0) {
      ++found;
      EXPECT_TRUE(std::binary_search(hull->vertices.begin(), hull->vertices.end(), int(i))) << i;
    }
  EXPECT_GT(found, kDirections);
}

TEST(DominantDirections, ConvexHullOfACubeHasItsEightCorners) {
  Eigen::MatrixXd p(3, 9);
  for (int i = 0; i < 8; ++i) p.col(i) << (i & 1), (i >> 1 & 1), (i >> 2 & 1);
  p.col(8) << 0.5, 0.5, 0.5;
  auto hull = convexHull(p);
  ASSERT_TRUE(hull.has_value());
  EXPECT_EQ(hull->vertices, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(hull->facets.size(), 12u);  // triangulated (Qt)
  auto flat = convexHull(Eigen::MatrixXd::Zero(3, 5));
  ASSERT_FALSE(flat.has_value());
  EXPECT_EQ(flat.error().message.rfind("convex hull: qhull failed", 0), 0u) << flat.error().message;
}

TEST(DominantDirections, TwoDimensionalEmbeddingFollowsTheCircle) {
  const Corpus c = makeCorpus(5);
  auto d = findDominantDirections(c.samples);
  ASSERT_TRUE(d.has_value());
  auto fan = buildSimplexFan(*d, 2);
  ASSERT_TRUE(fan.has_value()) << fan.error().message;
  const std::vector<int> m = match(*d, c.planted, 5.0);
  // Consecutive directions of the cyclic order are neighbours on the planted circle.
  for (int k = 0; k < kDirections; ++k) {
    const int a = c.circlePosition[m[fan->cyclicOrder[k]]];
    const int b = c.circlePosition[m[fan->cyclicOrder[(k + 1) % kDirections]]];
    const int step = (b - a + kDirections) % kDirections;
    EXPECT_TRUE(step == 1 || step == kDirections - 1) << "k = " << k;
  }
}

TEST(DominantDirections, ProjectionLandsOnTheDirectionOfItsRay) {
  const Corpus c = makeCorpus(6, 0.01f);
  auto d = findDominantDirections(c.samples);
  ASSERT_TRUE(d.has_value());
  auto fan = buildSimplexFan(*d, 2);
  ASSERT_TRUE(fan.has_value());
  const ExpressionManifold manifold(*fan);
  const std::vector<int> m = match(*d, c.planted, 5.0);
  for (int k = 0; k < kDirections; ++k) {
    const Eigen::VectorXf frame = c.neutral + 1.5f * c.planted.col(k);
    const ManifoldProjection p = manifold.project(frame);
    ASSERT_GE(p.nearestDirection, 0);
    EXPECT_EQ(m[p.nearestDirection], k);
    EXPECT_NEAR(p.radius, 0.5f, 0.05f);
    EXPECT_LT(p.error, 0.1f);
  }
}

TEST(DominantDirections, OctahedronSphereMeshHasEightCellsOfOneOctant) {
  Eigen::MatrixXf d = Eigen::MatrixXf::Zero(5, 6);
  for (int k = 0; k < 3; ++k) d(k, 2 * k) = 1.f, d(k, 2 * k + 1) = -1.f;
  auto mesh = buildSphereMesh(d, 3);
  ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
  ASSERT_EQ(mesh->cells.cols(), 8);
  EXPECT_NEAR(mesh->cost, 4 * M_PI, 1e-6);
  for (int t = 0; t < 8; ++t)
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        EXPECT_NE(mesh->cells(i, t) / 2, mesh->cells(j, t) / 2) << "antipodal pair in a cell";
  EXPECT_NEAR(solidAngle(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()),
              M_PI / 2, 1e-12);
}

TEST(DominantDirections, ProjectionErrorDecreasesWithDimension) {
  // A corpus that is a union of planar sectors between neighbouring directions: mixtures of
  // two and three directions, so the error must drop from 1D to 2D and keep not increasing.
  const Corpus c = makeCorpus(7);
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u01(0.f, 1.f);
  std::uniform_int_distribution<int> pick(0, kDirections - 1);
  Eigen::MatrixXf mixed(kDims, 900);
  for (int i = 0; i < 900; ++i) {
    Eigen::VectorXf v = c.neutral;
    for (int j = 0; j < 1 + i % 3; ++j) v += 3.f * u01(rng) / (1 + i % 3) * c.planted.col(pick(rng));
    mixed.col(i) = v;
  }
  Eigen::MatrixXf all(kDims, c.samples.cols() + mixed.cols());
  all << c.samples, mixed;
  DominantDirectionOptions o;
  o.neutralIndex = 0;
  auto d = findDominantDirections(c.samples, o);
  ASSERT_TRUE(d.has_value());
  const std::vector<DimensionalityRow> rows = dimensionalityStudy(all, *d, 8);
  ASSERT_EQ(rows.size(), 8u);
  for (int n = 1; n <= 5; ++n) EXPECT_TRUE(rows[n - 1].available) << rows[n - 1].reason;
  EXPECT_LT(rows[1].meanError, 0.8 * rows[0].meanError);
  EXPECT_LT(rows[1].p98Error, rows[0].p98Error);
  for (int n = 2; n <= 5; ++n) EXPECT_LE(rows[n - 1].meanError, rows[n - 2].meanError * 1.05) << n;
  // Six directions cannot carry a 6D fan (7 needed).
  EXPECT_FALSE(rows[5].available);
  EXPECT_EQ(rows[5].reason, "expression manifold: sphere mesh: a 6D manifold needs at least 7 "
                            "dominant directions, have 6");
}

}  // namespace
}  // namespace mimic::analysis
