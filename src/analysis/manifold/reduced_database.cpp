#include "analysis/manifold/reduced_database.h"

#include <cassert>

namespace mimic::analysis {

ReducedDatabase selectReducedDatabase(const Eigen::MatrixXf& samples, int neutralIndex,
                                      int maxElements, double tolerance) {
  const Eigen::Index n = samples.cols();
  assert(neutralIndex >= 0 && neutralIndex < n && maxElements >= 1);
  // Residuals of every frame with respect to the affine hull of the selection.
  Eigen::MatrixXd r = samples.cast<double>().colwise() - samples.col(neutralIndex).cast<double>();
  ReducedDatabase out;
  auto record = [&](int frame) {
    const Eigen::VectorXd e = r.colwise().norm();
    out.frames.push_back(frame);
    out.steps.push_back({frame, e.mean(), e.maxCoeff()});
    return e;
  };
  Eigen::VectorXd err = record(neutralIndex);
  while (static_cast<int>(out.frames.size()) < std::min<Eigen::Index>(maxElements, n)) {
    Eigen::Index worst;
    if (err.maxCoeff(&worst) <= tolerance) break;
    Eigen::VectorXd q = r.col(worst) / err(worst);
    // Re-orthogonalise against rounding: one more pass of the residual update is implicit
    // because r is kept orthogonal to every earlier q.
    r -= q * (q.transpose() * r);
    r.col(worst).setZero();
    err = record(static_cast<int>(worst));
  }
  return out;
}

}  // namespace mimic::analysis
