// Closest point of a simplex to a point: the clamped orthogonal projection of thesis 3.2.2.3.
//
// "After projecting the considered expression on the linear space spanned by the simplex, one
// must make sure that the projected point lies within the simplex' boundaries." We solve that
// exactly as the small constrained least-squares problem
//     min_l || V l - x ||^2   subject to  l >= 0, sum(l) = 1
// (barycentric coordinates l over the m vertices, the columns of V) with a primal active-set
// method (Lawson-Hanson style, with the equality constraint kept in every sub-problem). Only
// the m x m Gram matrix G = V^T V and h = V^T x enter, so a caller that precomputes G pays
// O(D m) per query. Pure functions, re-entrant.
#pragma once

#include <Eigen/Core>

namespace mimic::analysis {

struct SimplexProjection {
  Eigen::VectorXd barycentric;  // m coordinates, >= 0, summing to 1
  double squaredDistance = 0;   // || V l - x ||^2 (clamped at 0)
};

// `gram` = V^T V (m x m), `h` = V^T x, `xx` = x^T x. Affinely dependent vertices are allowed
// (the minimum-norm solution of each sub-problem is used).
SimplexProjection projectOntoSimplexGram(const Eigen::MatrixXd& gram, const Eigen::VectorXd& h,
                                         double xx);

// Convenience form with the vertices as the columns of `vertices` (D x m, m >= 1).
SimplexProjection projectOntoSimplex(const Eigen::MatrixXd& vertices, const Eigen::VectorXd& x);

}  // namespace mimic::analysis
