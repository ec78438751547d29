#include "analysis/manifold/simplex_projection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <vector>

namespace mimic::analysis {

namespace {

// Minimiser of 1/2 z^T G z - h^T z over the affine set sum(z) = 1, restricted to `active`.
Eigen::VectorXd solveOnFace(const Eigen::MatrixXd& gram, const Eigen::VectorXd& h,
                            const std::vector<int>& active) {
  const int k = static_cast<int>(active.size());
  Eigen::VectorXd z = Eigen::VectorXd::Zero(gram.rows());
  if (k == 1) {
    z(active[0]) = 1.0;
    return z;
  }
  // Eliminate the constraint: z = e_a0 + sum_j t_j (e_aj - e_a0), j = 1..k-1.
  const int a0 = active[0];
  Eigen::MatrixXd q(k - 1, k - 1);
  Eigen::VectorXd r(k - 1);
  for (int i = 1; i < k; ++i) {
    const int ai = active[i];
    r(i - 1) = (h(ai) - h(a0)) - (gram(ai, a0) - gram(a0, a0));
    for (int j = 1; j < k; ++j) {
      const int aj = active[j];
      q(i - 1, j - 1) = gram(ai, aj) - gram(ai, a0) - gram(a0, aj) + gram(a0, a0);
    }
  }
  Eigen::VectorXd t;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(q);
  const double scale = std::max(q.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  if (ldlt.info() == Eigen::Success && ldlt.isPositive() &&
      ldlt.vectorD().minCoeff() > 1e-12 * scale) {
    t = ldlt.solve(r);
  } else {
    t = q.completeOrthogonalDecomposition().solve(r);  // degenerate face: min-norm solution
  }
  z(a0) = 1.0 - t.sum();
  for (int i = 1; i < k; ++i) z(active[i]) = t(i - 1);
  return z;
}

}  // namespace

SimplexProjection projectOntoSimplexGram(const Eigen::MatrixXd& gram, const Eigen::VectorXd& h,
                                         double xx) {
  const int m = static_cast<int>(gram.rows());
  assert(m >= 1 && gram.cols() == m && h.size() == m);
  const double tol = 1e-12 * std::max(1.0, gram.diagonal().maxCoeff());
  // Feasible start: the centroid, every vertex active.
  Eigen::VectorXd l = Eigen::VectorXd::Constant(m, 1.0 / m);
  std::vector<int> active(m);
  for (int i = 0; i < m; ++i) active[i] = i;
  std::vector<bool> isActive(m, true);
  for (int outer = 0; outer < 4 * m + 8; ++outer) {
    // Inner loop: move towards the face minimiser, dropping vertices that hit zero.
    for (int inner = 0; inner <= m; ++inner) {
      const Eigen::VectorXd z = solveOnFace(gram, h, active);
      double alpha = 1.0;
      int blocking = -1;
      for (int i : active)
        if (z(i) < 0.0) {
          const double a = l(i) / (l(i) - z(i));
          if (a < alpha) alpha = a, blocking = i;
        }
      l += alpha * (z - l);
      if (blocking < 0) break;
      std::vector<int> kept;
      for (int i : active)
        if (i != blocking && l(i) > 1e-15) kept.push_back(i);
        else l(i) = 0.0, isActive[i] = false;
      if (kept.empty()) kept.push_back(blocking), isActive[blocking] = true, l(blocking) = 1.0;
      active = kept;
    }
    for (int i = 0; i < m; ++i) l(i) = isActive[i] ? std::max(l(i), 0.0) : 0.0;
    l /= l.sum();
    // KKT: gradient g = G l - h equal on the active set, not smaller elsewhere.
    const Eigen::VectorXd g = gram * l - h;
    double level = 0;
    for (int i : active) level += g(i);
    level /= static_cast<double>(active.size());
    int enter = -1;
    double most = -tol;
    for (int j = 0; j < m; ++j)
      if (!isActive[j] && g(j) - level < most) most = g(j) - level, enter = j;
    if (enter < 0) break;
    active.push_back(enter);
    isActive[enter] = true;
  }
  SimplexProjection out;
  out.barycentric = l;
  out.squaredDistance = std::max(0.0, xx - 2.0 * h.dot(l) + l.dot(gram * l));
  return out;
}

SimplexProjection projectOntoSimplex(const Eigen::MatrixXd& vertices, const Eigen::VectorXd& x) {
  assert(vertices.rows() == x.size() && vertices.cols() >= 1);
  SimplexProjection p = projectOntoSimplexGram(vertices.transpose() * vertices,
                                               vertices.transpose() * x, x.squaredNorm());
  p.squaredDistance = (vertices * p.barycentric - x).squaredNorm();  // no cancellation
  return p;
}

}  // namespace mimic::analysis
