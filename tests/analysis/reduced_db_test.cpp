// Reduced database by bootstrapping (thesis 4.1.1, Algorithm 2) on clustered synthetic data.
#include "analysis/manifold/reduced_database.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <set>

namespace mimic::analysis {
namespace {

TEST(ReducedDatabase, PicksOneFramePerClusterFirstAndTheErrorDecreases) {
  // Neutral at the origin; 5 clusters at 5 e_k (k = 1..5) in 12D with noise 0.1; 60 each.
  std::mt19937 rng(4);
  std::normal_distribution<float> n01;
  constexpr int kClusters = 5, kPer = 60;
  Eigen::MatrixXf x(12, 1 + kClusters * kPer);
  std::vector<int> cluster(x.cols(), -1);
  x.col(0).setZero();
  for (int k = 0; k < kClusters; ++k)
    for (int i = 0; i < kPer; ++i) {
      const int j = 1 + k * kPer + i;
      for (int d = 0; d < 12; ++d) x(d, j) = 0.1f * n01(rng);
      x(1 + k, j) += 5.f * (1 + 0.2f * k);
      cluster[j] = k;
    }
  const ReducedDatabase db = selectReducedDatabase(x, 0, 20);
  // 13 frames span the 12D space: everything is reconstructed and the selection stops.
  ASSERT_EQ(db.frames.size(), 13u);
  ASSERT_EQ(db.steps.size(), 13u);
  EXPECT_LT(db.steps.back().maxError, 1e-5);
  EXPECT_EQ(db.frames[0], 0);
  std::set<int> first;
  for (int i = 1; i <= kClusters; ++i) first.insert(cluster[db.frames[i]]);
  EXPECT_EQ(first.size(), static_cast<size_t>(kClusters)) << "a cluster was picked twice first";
  for (size_t i = 1; i < db.steps.size(); ++i) {
    EXPECT_LE(db.steps[i].meanError, db.steps[i - 1].meanError + 1e-9) << i;
    EXPECT_LE(db.steps[i].maxError, db.steps[i - 1].maxError + 1e-9) << i;
  }
  // After one frame per cluster only the noise is left (12D noise of 0.1: ~0.35 at most ~1).
  EXPECT_LT(db.steps[kClusters].maxError, 1.0);
  EXPECT_GT(db.steps[kClusters - 1].maxError, 4.0);
}

TEST(ReducedDatabase, ErrorIsTheDistanceToTheAffineHullOfTheSelection) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n01;
  Eigen::MatrixXf x(6, 40);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 40; ++j) x(i, j) = n01(rng);
  const ReducedDatabase db = selectReducedDatabase(x, 7, 4);
  ASSERT_EQ(db.frames.size(), 4u);
  // PCA on the 4 selected frames keeping all 3 modes = projection on their affine hull.
  Eigen::MatrixXd e(6, 3);
  for (int k = 1; k < 4; ++k) e.col(k - 1) = (x.col(db.frames[k]) - x.col(db.frames[0])).cast<double>();
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(e).householderQ() * Eigen::MatrixXd::Identity(6, 3);
  double sum = 0, worst = 0;
  for (int j = 0; j < 40; ++j) {
    const Eigen::VectorXd r = (x.col(j) - x.col(db.frames[0])).cast<double>();
    const double err = (r - q * (q.transpose() * r)).norm();
    sum += err;
    worst = std::max(worst, err);
  }
  EXPECT_NEAR(db.steps[3].meanError, sum / 40, 1e-5);
  EXPECT_NEAR(db.steps[3].maxError, worst, 1e-5);
}

TEST(ReducedDatabase, StopsWhenEverythingIsReconstructed) {
  Eigen::MatrixXf x = Eigen::MatrixXf::Zero(3, 10);
  for (int j = 0; j < 10; ++j) x(0, j) = static_cast<float>(j);  // all on one line
  const ReducedDatabase db = selectReducedDatabase(x, 0, 35);
  EXPECT_EQ(db.frames, (std::vector<int>{0, 9}));
  EXPECT_NEAR(db.steps.back().maxError, 0.0, 1e-6);
}

}  // namespace
}  // namespace mimic::analysis
