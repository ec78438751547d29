// Principal component analysis of column samples, with the Gram-matrix ("snapshot") trick.
//
// Used for the three PCAs of the AAM (thesis 3.1.1, eq. 3.1-3.3). A PCA is a plain struct so a
// model file can store it as it is.
#pragma once

#include <Eigen/Core>

namespace mimic::analysis {

// A linear subspace model x ~ mean + modes * b.
struct Pca {
  Eigen::VectorXf mean;       // D
  Eigen::MatrixXf modes;      // D x K, orthonormal columns, by decreasing variance
  Eigen::VectorXf variances;  // K, variance of each mode (sample variance, divisor N-1)
  float totalVariance = 0.f;  // variance of the data before truncation (sum over all modes)

  int numModes() const { return static_cast<int>(modes.cols()); }
  // Fraction of the total variance the kept modes explain.
  float keptFraction() const;
  // b = modes^T (x - mean).
  Eigen::VectorXf project(const Eigen::VectorXf& x) const;
  // mean + modes * b.
  Eigen::VectorXf reconstruct(const Eigen::VectorXf& b) const;
};

// PCA of the columns of `samples` (D x N, N >= 2), keeping the fewest modes whose variance
// reaches `varianceFraction` (0 < f <= 1) of the total, and at most `maxModes` (<= 0: no limit).
// When N < D the eigenproblem is solved on the N x N Gram matrix (snapshot method), so a
// texture of thousands of pixels costs O(D N^2), not O(D^3). Modes of numerically zero variance
// are never kept. Deterministic: each mode's sign is fixed so its largest |component| is > 0.
Pca computePca(const Eigen::MatrixXf& samples, float varianceFraction, int maxModes = 0);

}  // namespace mimic::analysis
