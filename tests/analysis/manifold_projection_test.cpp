// Clamped orthogonal projection on simplices and on the simplex fan (thesis 3.2.2.3).
#include "analysis/manifold/expression_manifold.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

#include "analysis/manifold/simplex_projection.h"

namespace mimic::analysis {
namespace {

Eigen::MatrixXd randomMatrix(int r, int c, std::mt19937& rng) {
  std::normal_distribution<double> n01;
  Eigen::MatrixXd m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = n01(rng);
  return m;
}

// Brute force: best clamped point over every face of the simplex (affine LS on each face,
// kept when its coordinates are >= 0).
double bruteForceDistance(const Eigen::MatrixXd& v, const Eigen::VectorXd& x) {
  const int m = static_cast<int>(v.cols());
  double best = std::numeric_limits<double>::infinity();
  for (int mask = 1; mask < (1 << m); ++mask) {
    std::vector<int> idx;
    for (int i = 0; i < m; ++i)
      if (mask & (1 << i)) idx.push_back(i);
    const int k = static_cast<int>(idx.size());
    Eigen::MatrixXd e(v.rows(), k - 1);
    for (int j = 1; j < k; ++j) e.col(j - 1) = v.col(idx[j]) - v.col(idx[0]);
    Eigen::VectorXd t = k > 1 ? Eigen::VectorXd(e.colPivHouseholderQr().solve(x - v.col(idx[0])))
                              : Eigen::VectorXd();
    if (k > 1 && (t.minCoeff() < -1e-12 || t.sum() > 1 + 1e-12)) continue;
    const Eigen::VectorXd p = v.col(idx[0]) + (k > 1 ? Eigen::VectorXd(e * t) : Eigen::VectorXd::Zero(v.rows()));
    best = std::min(best, (p - x).squaredNorm());
  }
  return best;
}

TEST(SimplexProjection, PointsInsideAreReturnedExactly) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  for (int m = 1; m <= 9; ++m)
    for (int rep = 0; rep < 10; ++rep) {
      const Eigen::MatrixXd v = randomMatrix(30, m, rng);
      Eigen::VectorXd l(m);
      for (int i = 0; i < m; ++i) l(i) = u(rng);
      l /= l.sum();
      const SimplexProjection p = projectOntoSimplex(v, v * l);
      EXPECT_LT((p.barycentric - l).cwiseAbs().maxCoeff(), 1e-9) << "m = " << m;
      EXPECT_LT(p.squaredDistance, 1e-18);
    }
}

TEST(SimplexProjection, OutsidePointsMatchBruteForce) {
  std::mt19937 rng(2);
  for (int m = 2; m <= 7; ++m)
    for (int rep = 0; rep < 25; ++rep) {
      const Eigen::MatrixXd v = randomMatrix(12, m, rng);
      const Eigen::VectorXd x = 2.0 * randomMatrix(12, 1, rng);
      const SimplexProjection p = projectOntoSimplex(v, x);
      EXPECT_GE(p.barycentric.minCoeff(), 0.0);
      EXPECT_NEAR(p.barycentric.sum(), 1.0, 1e-12);
      EXPECT_NEAR(p.squaredDistance, bruteForceDistance(v, x), 1e-9 * (1 + p.squaredDistance))
          << "m = " << m << " rep = " << rep;
    }
}

// A 2D fan of 5 directions in 10D around a neutral at (1, 1, ..., 1).
SimplexFanData fiveDirectionFan(std::mt19937& rng) {
  DominantDirections dirs;
  dirs.neutral = Eigen::VectorXf::Ones(10);
  dirs.directions = Eigen::MatrixXf::Zero(10, 5);
  for (int k = 0; k < 5; ++k) {
    dirs.directions(0, k) = 3.f * std::cos(2 * M_PI * k / 5);
    dirs.directions(1, k) = 3.f * std::sin(2 * M_PI * k / 5);
    dirs.directions(2 + k, k) = 1.f;  // each leaves the plane differently
  }
  auto fan = buildSimplexFan(dirs, 2);
  EXPECT_TRUE(fan.has_value());
  return *fan;
}

TEST(ExpressionManifold, PointsInsideAFanTriangleProjectExactly) {
  std::mt19937 rng(3);
  const ExpressionManifold m(fiveDirectionFan(rng));
  ASSERT_EQ(m.numSimplices(), 5);
  const std::vector<int>& order = m.data().cyclicOrder;
  ASSERT_EQ(order.size(), 5u);
  std::uniform_real_distribution<float> u(0.05f, 0.6f);
  for (int s = 0; s < 5; ++s) {
    const Eigen::Vector2f w(u(rng), u(rng) * 0.6f);
    const Eigen::VectorXf c = m.pointOnSimplex(s, w);
    const ManifoldProjection p = m.project(c);
    EXPECT_EQ(p.simplex, s);
    EXPECT_LT((p.weights - w).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_LT(p.error, 1e-5f);
    EXPECT_NEAR(p.radius, w.sum(), 1e-5f);
    EXPECT_NEAR(p.point.norm(), w.sum(), 1e-5f);
    EXPECT_EQ(p.nearestDirection, m.data().simplices(w(0) >= w(1) ? 0 : 1, s));
    // The disk angle lies between the two directions' angles, in proportion to the weights.
    const int a = m.data().simplices(0, s);
    const float ta = std::atan2(m.data().embedding(1, a), m.data().embedding(0, a));
    float angle = std::atan2(p.point(1), p.point(0)) - ta;
    if (angle < -1e-4f) angle += 2 * M_PI;
    EXPECT_NEAR(angle, 2 * M_PI / 5 * w(1) / w.sum(), 1e-4f);
  }
  const ManifoldProjection atNeutral = m.project(m.data().neutral);
  EXPECT_EQ(atNeutral.nearestDirection, -1);
  EXPECT_FLOAT_EQ(atNeutral.radius, 0.f);
}

TEST(ExpressionManifold, FarPointsAreClampedOntoTheFan) {
  std::mt19937 rng(4);
  const ExpressionManifold m(fiveDirectionFan(rng));
  // Twice the extreme expression of direction 2, plus an orthogonal offset.
  Eigen::VectorXf c = m.data().neutral + 2.f * m.data().directions.col(2);
  c(9) += 0.5f;  // dimension 9 is only touched by direction... none (2 + k <= 6)
  const ManifoldProjection p = m.project(c);
  EXPECT_NEAR(p.radius, 1.f, 1e-5f);
  EXPECT_EQ(p.nearestDirection, 2);
  const float expected = (c - (m.data().neutral + m.data().directions.col(2))).norm();
  EXPECT_NEAR(p.error, expected, 1e-4f);
}

TEST(ExpressionManifold, OneDimensionalFanIsTheSetOfSegments) {
  DominantDirections dirs;
  dirs.neutral = Eigen::VectorXf::Zero(3);
  dirs.directions = Eigen::Matrix3f::Identity() * 2.f;
  auto fan = buildSimplexFan(dirs, 1);
  ASSERT_TRUE(fan.has_value());
  const ExpressionManifold m(*fan);
  const ManifoldProjection p = m.project(Eigen::Vector3f(0.5f, 1.f, 0.f));
  EXPECT_EQ(p.nearestDirection, 1);
  EXPECT_NEAR(p.radius, 0.5f, 1e-6f);
  EXPECT_NEAR(p.error, 0.5f, 1e-6f);
}

TEST(ExpressionManifold, TooFewDirectionsFailWithAMessage) {
  DominantDirections dirs;
  dirs.neutral = Eigen::VectorXf::Zero(4);
  dirs.directions = Eigen::MatrixXf::Identity(4, 2);
  auto fan = buildSimplexFan(dirs, 2);
  ASSERT_FALSE(fan.has_value());
  EXPECT_EQ(fan.error().message,
            "expression manifold: a 2D manifold needs at least 3 dominant directions, have 2");
}

}  // namespace
}  // namespace mimic::analysis
