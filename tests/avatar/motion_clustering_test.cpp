// Noise clusters (thesis 5.2.3): spectral clustering must recover planted groups, and k must
// come from the eigengap.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "avatar/learning/spectral_clustering.h"
#include "avatar/motion/motion_rng.h"

namespace mimic::avatar {
namespace {

// n nodes in `groups` planted groups (sizes vary); markers of a group share a latent velocity
// signal plus independent noise, like coordinated facial markers.
struct Planted {
  std::vector<int> truth;
  Eigen::MatrixXd signals;  // frames x nodes
};

Planted plant(const std::vector<int>& sizes, int frames, double noise, uint64_t seed) {
  MotionRng rng(seed);
  Planted p;
  for (size_t g = 0; g < sizes.size(); ++g)
    for (int i = 0; i < sizes[g]; ++i) p.truth.push_back(static_cast<int>(g));
  const int n = static_cast<int>(p.truth.size());
  Eigen::MatrixXd latent(frames, sizes.size());
  for (int k = 0; k < frames; ++k)
    for (size_t g = 0; g < sizes.size(); ++g) latent(k, g) = rng.normal();
  p.signals.resize(frames, n);
  for (int k = 0; k < frames; ++k) {
    double pos = 0;
    for (int i = 0; i < n; ++i) {
      pos = (k == 0 ? 0.0 : p.signals(k - 1, i)) + latent(k, p.truth[i]) + noise * rng.normal();
      p.signals(k, i) = pos;  // integrate: the affinity works on first differences
    }
  }
  return p;
}

// Same partition up to renaming.
bool samePartition(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) return false;
  std::map<int, int> ab, ba;
  for (size_t i = 0; i < a.size(); ++i) {
    if (ab.count(a[i]) && ab[a[i]] != b[i]) return false;
    if (ba.count(b[i]) && ba[b[i]] != a[i]) return false;
    ab[a[i]] = b[i];
    ba[b[i]] = a[i];
  }
  return true;
}

TEST(SpectralClustering, RecoversFivePlantedClustersWithEigengapK) {
  // 68 "markers" in five groups of uneven size, as on a face.
  const Planted p = plant({17, 10, 9, 12, 20}, 2000, 1.0, 3);
  const Eigen::MatrixXd signals[] = {p.signals};
  const Eigen::MatrixXd W = synchronyAffinity(signals);
  const SpectralResult r = spectralCluster(W, {.kMin = 2, .kMax = 10});
  EXPECT_EQ(r.k, 5);
  EXPECT_TRUE(samePartition(r.labels, p.truth));
  EXPECT_GT(r.eigengap, 0.2);
}

TEST(SpectralClustering, RecoversTwoAndEightClusters) {
  for (const std::vector<int>& sizes : {std::vector<int>{30, 38}, std::vector<int>(8, 8)}) {
    const Planted p = plant(sizes, 3000, 1.0, 11);
    const Eigen::MatrixXd signals[] = {p.signals};
    const SpectralResult r = spectralCluster(synchronyAffinity(signals), {.kMin = 2, .kMax = 10});
    EXPECT_EQ(r.k, static_cast<int>(sizes.size()));
    EXPECT_TRUE(samePartition(r.labels, p.truth));
  }
}

TEST(SpectralClustering, FixedKAndDeterministicLabels) {
  const Planted p = plant({20, 20, 28}, 1500, 1.0, 5);
  const Eigen::MatrixXd signals[] = {p.signals};
  const Eigen::MatrixXd W = synchronyAffinity(signals);
  const SpectralResult a = spectralCluster(W, {.kFixed = 3, .seed = 9});
  const SpectralResult b = spectralCluster(W, {.kFixed = 3, .seed = 9});
  EXPECT_EQ(a.k, 3);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.labels.front(), 0);  // renumbered by first appearance
  EXPECT_TRUE(samePartition(a.labels, p.truth));
}

TEST(SpectralClustering, SynchronyAffinityIgnoresInvalidFrames) {
  Planted p = plant({5, 5}, 500, 0.5, 2);
  Eigen::MatrixXd withGaps = p.signals;
  for (int k = 100; k < 150; ++k) withGaps.row(k).setConstant(NAN);
  const Eigen::MatrixXd a[] = {p.signals}, b[] = {withGaps};
  const Eigen::MatrixXd Wa = synchronyAffinity(a), Wb = synchronyAffinity(b);
  EXPECT_TRUE(Wb.allFinite());
  EXPECT_NEAR((Wa - Wb).cwiseAbs().maxCoeff(), 0.0, 0.1);
  EXPECT_GT(Wb(0, 1), 0.5);   // same group: synchronised
  EXPECT_LT(Wb(0, 7), 0.25);  // different groups
}

}  // namespace
}  // namespace mimic::avatar
