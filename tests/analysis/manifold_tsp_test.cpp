// The summed-angle embedding (thesis eq. 3.7) is a TSP: the heuristic must find the Held-Karp
// optimum on small instances.
#include "analysis/manifold/angle_tsp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

namespace mimic::analysis {
namespace {

Eigen::MatrixXf randomDirections(int dims, int n, std::mt19937& rng) {
  std::normal_distribution<float> n01;
  Eigen::MatrixXf d(dims, n);
  for (int i = 0; i < dims; ++i)
    for (int j = 0; j < n; ++j) d(i, j) = n01(rng);
  return d;
}

TEST(AngleTsp, HeldKarpFindsTheCircleOrder) {
  // 7 directions on a circle (in 8D), shuffled: the optimal tour walks around the circle.
  const int perm[7] = {3, 0, 5, 1, 6, 2, 4};  // direction k is at angle 2 pi perm[k] / 7
  Eigen::MatrixXf d = Eigen::MatrixXf::Zero(8, 7);
  for (int k = 0; k < 7; ++k) {
    d(2, k) = std::cos(2 * M_PI * perm[k] / 7);
    d(5, k) = std::sin(2 * M_PI * perm[k] / 7);
  }
  const Tour t = solveTspExact(angleMatrix(d));
  EXPECT_NEAR(t.cost, 2 * M_PI, 1e-5);
  ASSERT_EQ(t.order.size(), 7u);
  for (int k = 0; k < 7; ++k) {
    const int step = (perm[t.order[(k + 1) % 7]] - perm[t.order[k]] + 7) % 7;
    EXPECT_TRUE(step == 1 || step == 6) << "k = " << k;
  }
}

TEST(AngleTsp, HeuristicMatchesHeldKarpOnRandomInstances) {
  std::mt19937 rng(11);
  int instances = 0;
  for (int n = 4; n <= 12; ++n)
    for (int rep = 0; rep < 12; ++rep) {
      const Eigen::MatrixXd c = angleMatrix(randomDirections(8, n, rng));
      const Tour exact = solveTspExact(c);
      const Tour heuristic = solveTspHeuristic(c, 5);
      ASSERT_NEAR(heuristic.cost, exact.cost, 1e-9) << "n = " << n << " rep = " << rep;
      EXPECT_NEAR(heuristic.cost, tourCost(c, heuristic.order), 1e-12);
      ++instances;
    }
  EXPECT_EQ(instances, 9 * 12);
}

TEST(AngleTsp, HeuristicMatchesHeldKarpOnClusteredDirections) {
  // Clustered directions (several near-duplicates) make many near-ties: a harder case.
  std::mt19937 rng(23);
  std::normal_distribution<float> n01;
  for (int rep = 0; rep < 20; ++rep) {
    Eigen::MatrixXf centres = randomDirections(8, 4, rng);
    Eigen::MatrixXf d(8, 11);
    for (int j = 0; j < 11; ++j) {
      d.col(j) = centres.col(j % 4).normalized();
      for (int i = 0; i < 8; ++i) d(i, j) += 0.15f * n01(rng);
    }
    const Eigen::MatrixXd c = angleMatrix(d);
    EXPECT_NEAR(solveTspHeuristic(c, 2).cost, solveTspExact(c).cost, 1e-9) << "rep " << rep;
  }
}

TEST(AngleTsp, ToursAreCanonicalPermutations) {
  std::mt19937 rng(5);
  const Eigen::MatrixXd c = angleMatrix(randomDirections(8, 30, rng));
  const Tour t = solveTspHeuristic(c);
  ASSERT_EQ(t.order.size(), 30u);
  std::vector<int> sorted = t.order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 30; ++i) EXPECT_EQ(sorted[i], i);
  EXPECT_EQ(t.order[0], 0);
  EXPECT_LT(t.order[1], t.order.back());
  // Better than the identity tour by a clear margin on random directions.
  std::vector<int> identity(30);
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_LT(t.cost, 0.8 * tourCost(c, identity));
}

}  // namespace
}  // namespace mimic::analysis
