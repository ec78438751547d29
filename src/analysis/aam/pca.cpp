#include "analysis/aam/pca.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>

namespace mimic::analysis {

float Pca::keptFraction() const {
  return totalVariance > 0.f ? variances.sum() / totalVariance : 1.f;
}

Eigen::VectorXf Pca::project(const Eigen::VectorXf& x) const {
  assert(x.size() == mean.size() && "Pca::project: dimension mismatch");
  return modes.transpose() * (x - mean);
}

Eigen::VectorXf Pca::reconstruct(const Eigen::VectorXf& b) const {
  assert(b.size() == modes.cols() && "Pca::reconstruct: coefficient count mismatch");
  return mean + modes * b;
}

Pca computePca(const Eigen::MatrixXf& samples, float varianceFraction, int maxModes) {
  assert(samples.cols() >= 2 && "computePca: need at least two samples");
  assert(varianceFraction > 0.f && varianceFraction <= 1.f);
  const Eigen::Index d = samples.rows();
  const Eigen::Index n = samples.cols();
  Pca pca;
  pca.mean = samples.rowwise().mean();
  // Double precision for the eigenproblem: textures have thousands of rows.
  const Eigen::MatrixXd x = (samples.colwise() - pca.mean).cast<double>();
  // The eigenvalues (of the covariance, descending) first; the eigenvectors only of the modes
  // kept (when n < d, mapping all n Gram eigenvectors into the D-dimensional space cost most of
  // a calibration's AAM build, for the few dozen modes the model keeps).
  Eigen::VectorXd eigenvalues;
  Eigen::MatrixXd gramVectors;  // n x n, when n < d: eigenvectors of x^T x, descending
  Eigen::MatrixXd vectors;      // d x d, when n >= d: eigenvectors of the covariance, descending
  if (n < d) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(x.transpose() * x);
    eigenvalues = es.eigenvalues().reverse() / static_cast<double>(n - 1);
    gramVectors = es.eigenvectors().rowwise().reverse();
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(x * x.transpose() /
                                                      static_cast<double>(n - 1));
    eigenvalues = es.eigenvalues().reverse();
    vectors = es.eigenvectors().rowwise().reverse();
  }
  eigenvalues = eigenvalues.cwiseMax(0.0);
  const double total = eigenvalues.sum();
  pca.totalVariance = static_cast<float>(total);
  const double tiny = std::max(total, 1e-30) * 1e-10;
  Eigen::Index keep = 0;
  double acc = 0;
  const Eigen::Index limit = maxModes > 0 ? std::min<Eigen::Index>(maxModes, eigenvalues.size())
                                          : eigenvalues.size();
  while (keep < limit && eigenvalues(keep) > tiny) {
    acc += eigenvalues(keep);
    ++keep;
    if (acc >= varianceFraction * total * (1.0 - 1e-9)) break;
  }
  if (n < d) {
    // u_k = x v_k / sqrt(lambda_k (n - 1)): unit vectors, as x^T x v_k = lambda_k (n - 1) v_k.
    // Kept modes have eigenvalues above `tiny`, so the scale is never zero.
    vectors = x * gramVectors.leftCols(keep);
    for (Eigen::Index k = 0; k < keep; ++k)
      vectors.col(k) /= std::sqrt(eigenvalues(k) * static_cast<double>(n - 1));
  }
  pca.modes.resize(d, keep);
  pca.variances.resize(keep);
  for (Eigen::Index k = 0; k < keep; ++k) {
    Eigen::VectorXd m = vectors.col(k);
    Eigen::Index arg;
    m.cwiseAbs().maxCoeff(&arg);
    if (m(arg) < 0) m = -m;
    pca.modes.col(k) = m.cast<float>();
    pca.variances(k) = static_cast<float>(eigenvalues(k));
  }
  return pca;
}

}  // namespace mimic::analysis
