// Meshes of dominant directions on a hypersphere, for manifolds of dimension >= 3.
//
// Thesis 3.2.2.2: in 3D the directions are connected into a triangle mesh of the sphere that
// minimises the summed solid angle of its cells (eq. 3.8), "a higher-order extension of the
// TSP". Simplification used here: the start mesh is the convex hull (Qhull, triangulated) of
// the unit directions projected on their n leading principal axes (uncentred: axes through the
// neutral) and renormalised onto the unit sphere S^(n-1); every point of a sphere is a hull
// vertex, so the hull is a triangulated sphere with all directions. For n = 3 that mesh is then
// improved by edge flips that lower the summed solid angle measured in full appearance space,
// until no flip helps (a local optimum of eq. 3.8; the thesis used simulated annealing). For
// n >= 4 the hull facets are used as they are (no cell-volume optimisation). The projected
// unit positions double as the embedding: where each direction sits on the control ball.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/error.h"

namespace mimic::analysis {

struct SphereMesh {
  Eigen::MatrixXi cells;      // n x n_c: direction indices of each (n-1)-simplex
  Eigen::MatrixXf embedding;  // n x n_d: unit positions of the directions on S^(n-1)
  double cost = 0;            // summed solid angle (n = 3; 0 otherwise)
};

// Solid angle (steradians) of the cone spanned by three vectors of any dimension (in their
// common 3D span), by Van Oosterom & Strackee.
double solidAngle(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& c);

// `directions`: N_a x n_d; needs n_d >= n + 1 and 3 <= n <= N_a.
core::Result<SphereMesh> buildSphereMesh(const Eigen::MatrixXf& directions, int n);

}  // namespace mimic::analysis
