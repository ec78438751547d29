#include "analysis/manifold/sphere_mesh.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "analysis/manifold/convex_hull.h"

namespace mimic::analysis {

double solidAngle(const Eigen::VectorXd& a0, const Eigen::VectorXd& b0, const Eigen::VectorXd& c0) {
  const Eigen::VectorXd a = a0.normalized(), b = b0.normalized(), c = c0.normalized();
  Eigen::Matrix3d g;
  g << 1, a.dot(b), a.dot(c), a.dot(b), 1, b.dot(c), a.dot(c), b.dot(c), 1;
  const double triple = std::sqrt(std::max(0.0, g.determinant()));  // |a . (b x c)|
  return 2.0 * std::atan2(triple, 1.0 + a.dot(b) + b.dot(c) + c.dot(a));
}

namespace {

using Tri = std::array<int, 3>;

std::pair<int, int> edgeKey(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

// Edge flips on a closed triangle mesh lowering the summed solid angle; returns the cost.
double flipToLocalOptimum(std::vector<Tri>& tris, const std::vector<Eigen::VectorXd>& u) {
  auto omega = [&](int a, int b, int c) { return solidAngle(u[a], u[b], u[c]); };
  bool improved = true;
  for (int pass = 0; pass < 200 && improved; ++pass) {
    improved = false;
    std::map<std::pair<int, int>, std::vector<int>> edgeTris;
    for (int t = 0; t < static_cast<int>(tris.size()); ++t)
      for (int k = 0; k < 3; ++k) edgeTris[edgeKey(tris[t][k], tris[t][(k + 1) % 3])].push_back(t);
    for (const auto& [edge, ts] : edgeTris) {
      if (ts.size() != 2) continue;
      const auto [a, b] = edge;
      auto other = [&](const Tri& t) {
        for (int v : t)
          if (v != a && v != b) return v;
        return -1;
      };
      const int c = other(tris[ts[0]]), d = other(tris[ts[1]]);
      if (c < 0 || d < 0 || c == d || edgeTris.count(edgeKey(c, d))) continue;
      // A (near-)antipodal edge spans no definite spherical triangle (eq. 3.8 is 0/0 there).
      if (u[c].dot(u[d]) < -1.0 + 1e-6) continue;
      const double before = omega(a, b, c) + omega(a, b, d);
      const double after = omega(a, c, d) + omega(b, c, d);
      if (after < before - 1e-12) {
        tris[ts[0]] = {a, c, d};
        tris[ts[1]] = {b, d, c};
        improved = true;
        break;  // the edge map is stale now
      }
    }
  }
  double cost = 0;
  for (const Tri& t : tris) cost += omega(t[0], t[1], t[2]);
  return cost;
}

}  // namespace

core::Result<SphereMesh> buildSphereMesh(const Eigen::MatrixXf& directions, int n) {
  const int na = static_cast<int>(directions.rows());
  const int nd = static_cast<int>(directions.cols());
  if (n < 3 || n > na)
    return core::fail("sphere mesh: dimension " + std::to_string(n) + " must be in 3.." +
                      std::to_string(na));
  if (nd < n + 1)
    return core::fail("sphere mesh: a " + std::to_string(n) + "D manifold needs at least " +
                      std::to_string(n + 1) + " dominant directions, have " + std::to_string(nd));
  Eigen::MatrixXd unit = directions.cast<double>();
  for (int i = 0; i < nd; ++i) unit.col(i).normalize();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(unit, Eigen::ComputeThinU);
  Eigen::MatrixXd low = svd.matrixU().leftCols(n).transpose() * unit;  // n x n_d
  for (int i = 0; i < nd; ++i) {
    const double len = low.col(i).norm();
    if (len < 1e-9) return core::fail("sphere mesh: a direction has no component in the leading " + std::to_string(n) + " axes");
    low.col(i) /= len;
  }
  auto hull = convexHull(low);
  if (!hull) return core::fail("sphere mesh: " + hull.error().message);
  if (static_cast<int>(hull->vertices.size()) != nd)
    return core::fail("sphere mesh: " + std::to_string(nd - hull->vertices.size()) +
                      " directions coincide after projection on " + std::to_string(n) + " axes");
  SphereMesh mesh;
  mesh.embedding = low.cast<float>();
  if (n == 3) {
    std::vector<Tri> tris;
    for (const auto& f : hull->facets)
      if (f.size() == 3) tris.push_back({f[0], f[1], f[2]});
    std::vector<Eigen::VectorXd> u(nd);
    for (int i = 0; i < nd; ++i) u[i] = unit.col(i);
    mesh.cost = flipToLocalOptimum(tris, u);
    mesh.cells.resize(3, static_cast<Eigen::Index>(tris.size()));
    for (size_t t = 0; t < tris.size(); ++t)
      for (int k = 0; k < 3; ++k) mesh.cells(k, t) = tris[t][k];
  } else {
    mesh.cells.resize(n, static_cast<Eigen::Index>(hull->facets.size()));
    for (size_t t = 0; t < hull->facets.size(); ++t) {
      if (static_cast<int>(hull->facets[t].size()) != n)
        return core::fail("sphere mesh: qhull returned a non-simplicial facet");
      for (int k = 0; k < n; ++k) mesh.cells(k, t) = hull->facets[t][k];
    }
  }
  return mesh;
}

}  // namespace mimic::analysis
