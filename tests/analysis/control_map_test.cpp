// Thin-plate-spline control mapping (thesis 4.3.2).
#include "analysis/manifold/control_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mimic::analysis {
namespace {

Eigen::MatrixXf diskPoints(int n) {
  Eigen::MatrixXf p(2, n + 1);
  p.col(0).setZero();
  for (int k = 0; k < n; ++k) p.col(k + 1) << std::cos(2 * M_PI * k / n), std::sin(2 * M_PI * k / n);
  return p;
}

Eigen::MatrixXf randomValues(int d, int k, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n01;
  Eigen::MatrixXf v(d, k);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < k; ++j) v(i, j) = n01(rng);
  return v;
}

TEST(ThinPlateSpline, InterpolatesControlPointsExactlyWithoutRegularisation) {
  const Eigen::MatrixXf p = diskPoints(7);
  const Eigen::MatrixXf v = randomValues(20, 8, 1);
  const ThinPlateSpline tps = ThinPlateSpline::fit(p, v, 0.f);
  for (int k = 0; k < 8; ++k) EXPECT_LT((tps.evaluate(p.col(k)) - v.col(k)).norm(), 1e-4f) << k;
}

TEST(ThinPlateSpline, ReproducesAffineFunctionsForAnyLambda) {
  const Eigen::MatrixXf p = diskPoints(6);
  Eigen::MatrixXf a = randomValues(5, 3, 2);
  Eigen::MatrixXf v(5, 7);
  for (int k = 0; k < 7; ++k) v.col(k) = a.col(0) + a.rightCols(2) * p.col(k);
  for (float lambda : {0.f, 0.1f, 10.f}) {
    const ThinPlateSpline tps = ThinPlateSpline::fit(p, v, lambda);
    const Eigen::Vector2f x(0.3f, -0.45f);
    EXPECT_LT((tps.evaluate(x) - (a.col(0) + a.rightCols(2) * x)).norm(), 1e-4f) << lambda;
    EXPECT_LT(tps.bendingEnergy(), 1e-6);
  }
}

TEST(ThinPlateSpline, RegularisationTradesAccuracyForSmoothness) {
  const Eigen::MatrixXf p = diskPoints(8);
  const Eigen::MatrixXf v = randomValues(10, 9, 3);
  double lastEnergy = std::numeric_limits<double>::infinity(), lastResidual = -1;
  for (float lambda : {0.f, 0.01f, 0.1f, 1.f}) {
    const ThinPlateSpline tps = ThinPlateSpline::fit(p, v, lambda);
    double residual = 0;
    for (int k = 0; k < 9; ++k) residual += (tps.evaluate(p.col(k)) - v.col(k)).squaredNorm();
    EXPECT_LT(tps.bendingEnergy(), lastEnergy) << lambda;
    EXPECT_GT(residual, lastResidual) << lambda;
    lastEnergy = tps.bendingEnergy();
    lastResidual = residual;
  }
}

TEST(ThinPlateSpline, IsSmoothAcrossControlPoints) {
  // Along a line through two control points the map has bounded slope and no kinks: second
  // differences shrink like h^2 (a piecewise-linear map would give O(h) at its kinks).
  const Eigen::MatrixXf p = diskPoints(6);
  const ThinPlateSpline tps = ThinPlateSpline::fit(p, randomValues(4, 7, 4), 0.f);
  auto f = [&](float t) { return tps.evaluate(Eigen::Vector2f(t, 0.f)); };
  for (float h : {1e-2f, 5e-3f}) {
    float worst = 0;
    for (float t = -0.98f; t <= 0.98f; t += 0.0137f)
      worst = std::max(worst, (f(t + h) - 2 * f(t) + f(t - h)).norm());
    EXPECT_LT(worst, 60.f * h * h) << h;  // |f''| bounded by ~60 on this data
  }
}

TEST(ControlMap, MapsTheDiskOntoTheFanDirections) {
  SimplexFanData fan;
  fan.dimension = 2;
  fan.neutral = Eigen::VectorXf::Constant(6, 0.2f);
  fan.directions = randomValues(6, 5, 5);
  fan.embedding = diskPoints(5).rightCols(5);
  const ThinPlateSpline cm = fitControlMap(fan, 0.f);
  EXPECT_LT((cm.evaluate(Eigen::Vector2f::Zero()) - fan.neutral).norm(), 1e-4f);
  for (int k = 0; k < 5; ++k)
    EXPECT_LT((cm.evaluate(fan.embedding.col(k)) - (fan.neutral + fan.directions.col(k))).norm(), 1e-4f);
  const ThinPlateSpline smooth = fitControlMap(fan, 0.5f);
  EXPECT_GT((smooth.evaluate(fan.embedding.col(0)) - (fan.neutral + fan.directions.col(0))).norm(), 1e-3f);
}

}  // namespace
}  // namespace mimic::analysis
