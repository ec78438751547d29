// Noise clusters: groups of markers whose motions are synchronised (thesis 5.2.3).
//
// "After measuring the synchronism of markers' motion, we performed spectral clustering to
// isolate group of markers whose movements are strongly coordinated"; the thesis found five.
// Synchrony here is the absolute correlation of the markers' velocities along their primary
// axes (synchronyAffinity). The affinity is sparsified to a symmetric k-nearest-neighbour graph
// (each marker keeps its nearestNeighbours most synchronous partners): on dlib tracks the
// residual head motion correlates every marker with every other a little, and the full graph
// then shows no cluster structure beyond k = 2. Clustering is Ng-Jordan-Weiss: symmetric
// normalised Laplacian,
// k from the largest eigengap in [kMin, kMax] (or fixed), rows of the first k eigenvectors
// normalised, then k-means (k-means++ seeding, seeded restarts). Labels are renumbered in
// order of first appearance so results are deterministic. Pure functions: thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace mimic::avatar {

struct SpectralOptions {
  int kMin = 2;
  int kMax = 10;
  int kFixed = 0;              // > 0: use this k instead of the eigengap
  int restarts = 20;           // k-means restarts
  int nearestNeighbours = 10;  // kNN sparsification of the affinity; 0 = keep the full graph
  uint64_t seed = 1;
};

struct SpectralResult {
  std::vector<int> labels;  // one per node, 0..k-1
  int k = 0;
  std::vector<double> eigenvalues;  // smallest Laplacian eigenvalues (up to kMax + 1)
  double eigengap = 0;              // eigenvalues[k] - eigenvalues[k-1]
};

// affinity: symmetric, non-negative, n x n (diagonal ignored). Requires n >= 2.
SpectralResult spectralCluster(const Eigen::MatrixXd& affinity, const SpectralOptions& options);

// |corr| of the first differences of each column, pooled over recordings, using the rows where
// the two columns are finite. Each matrix is frames x units with NaN for invalid samples.
Eigen::MatrixXd synchronyAffinity(std::span<const Eigen::MatrixXd> signals);

}  // namespace mimic::avatar
