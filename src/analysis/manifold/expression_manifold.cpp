#include "analysis/manifold/expression_manifold.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "analysis/manifold/angle_tsp.h"
#include "analysis/manifold/simplex_projection.h"
#include "analysis/manifold/sphere_mesh.h"

namespace mimic::analysis {

core::Result<SimplexFanData> buildSimplexFan(const DominantDirections& dirs, int n,
                                             const SimplexFanOptions& options) {
  const int nd = dirs.numDirections();
  const int na = static_cast<int>(dirs.directions.rows());
  if (n < 1 || n > 8 || n > na)
    return core::fail("expression manifold: dimension " + std::to_string(n) +
                      " must be in 1..min(8, N_a = " + std::to_string(na) + ")");
  SimplexFanData f;
  f.dimension = n;
  f.neutral = dirs.neutral;
  f.directions = dirs.directions;
  if (n == 1) {
    if (nd < 1) return core::fail("expression manifold: no dominant direction");
    f.simplices.resize(1, nd);
    for (int i = 0; i < nd; ++i) f.simplices(0, i) = i;
    f.embedding = Eigen::MatrixXf::Ones(1, nd);
    return f;
  }
  if (n == 2) {
    if (nd < 3)
      return core::fail("expression manifold: a 2D manifold needs at least 3 dominant "
                        "directions, have " + std::to_string(nd));
    const Eigen::MatrixXd angles = angleMatrix(dirs.directions);
    const Tour tour = solveTspHeuristic(angles, options.tspSeed);
    f.cyclicOrder = tour.order;
    f.embeddingCost = tour.cost;
    f.simplices.resize(2, nd);
    f.embedding.resize(2, nd);
    double theta = 0;
    for (int k = 0; k < nd; ++k) {
      const int a = tour.order[k], b = tour.order[(k + 1) % nd];
      f.simplices(0, k) = a;
      f.simplices(1, k) = b;
      f.embedding(0, a) = static_cast<float>(std::cos(theta));
      f.embedding(1, a) = static_cast<float>(std::sin(theta));
      theta += options.diskLayout == DiskLayout::kUniform
                   ? 2.0 * std::numbers::pi / nd
                   : 2.0 * std::numbers::pi * angles(a, b) / tour.cost;
    }
    return f;
  }
  auto mesh = buildSphereMesh(dirs.directions, n);
  if (!mesh) return core::fail("expression manifold: " + mesh.error().message);
  f.simplices = mesh->cells;
  f.embedding = mesh->embedding;
  f.embeddingCost = mesh->cost;
  return f;
}

ExpressionManifold::ExpressionManifold(SimplexFanData data) : data_(std::move(data)) {
  const int n = data_.dimension;
  assert(data_.simplices.rows() == n && data_.simplices.cols() >= 1 &&
         "ExpressionManifold: simplices must have `dimension` rows");
  assert(data_.neutral.size() == data_.directions.rows());
  directionsT_ = data_.directions.cast<double>().transpose();
  const Eigen::MatrixXd dirGram = directionsT_ * directionsT_.transpose();
  for (Eigen::Index s = 0; s < data_.simplices.cols(); ++s) {
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(n + 1, n + 1);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        g(i + 1, j + 1) = dirGram(data_.simplices(i, s), data_.simplices(j, s));
    grams_.push_back(std::move(g));
  }
  if (n == 2) {
    circleAngles_.resize(static_cast<size_t>(data_.directions.cols()));
    for (Eigen::Index i = 0; i < data_.directions.cols(); ++i) {
      double a = std::atan2(data_.embedding(1, i), data_.embedding(0, i));
      if (a < 0) a += 2.0 * std::numbers::pi;
      circleAngles_[i] = a;
    }
  }
}

float diskAngle(const SimplexFanData& fan, int k) {
  return std::atan2(fan.embedding(1, k), fan.embedding(0, k));
}

Eigen::VectorXf ExpressionManifold::controlPoint(int s, const Eigen::VectorXd& w) const {
  const int n = data_.dimension;
  const double r = w.sum();
  if (n == 1) return Eigen::VectorXf::Constant(1, static_cast<float>(r));
  if (r <= 0) return Eigen::VectorXf::Zero(n);
  if (n == 2) {
    // Sector of the disk: interpolate the angle from d_a to d_b going forward.
    const double ta = circleAngles_[data_.simplices(0, s)];
    double tb = circleAngles_[data_.simplices(1, s)];
    if (tb <= ta) tb += 2.0 * std::numbers::pi;
    const double t = ta + (w(1) / r) * (tb - ta);
    return Eigen::Vector2f(static_cast<float>(r * std::cos(t)), static_cast<float>(r * std::sin(t)));
  }
  Eigen::VectorXd p = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) p += w(i) * data_.embedding.col(data_.simplices(i, s)).cast<double>();
  const double len = p.norm();
  return len > 0 ? Eigen::VectorXf((r / len * p).cast<float>()) : Eigen::VectorXf::Zero(n);
}

ManifoldProjection ExpressionManifold::project(const Eigen::VectorXf& c) const {
  assert(c.size() == data_.neutral.size() && "ExpressionManifold::project: wrong dimension");
  const int n = data_.dimension;
  const Eigen::VectorXd y = (c - data_.neutral).cast<double>();
  const Eigen::VectorXd hAll = directionsT_ * y;
  const double yy = y.squaredNorm();
  double best = std::numeric_limits<double>::infinity();
  int bestS = 0;
  Eigen::VectorXd bestL;
  Eigen::VectorXd h(n + 1);
  h(0) = 0;
  for (int s = 0; s < numSimplices(); ++s) {
    for (int i = 0; i < n; ++i) h(i + 1) = hAll(data_.simplices(i, s));
    const SimplexProjection p = projectOntoSimplexGram(grams_[s], h, yy);
    if (p.squaredDistance < best - 1e-12 * std::max(1.0, yy)) {
      best = p.squaredDistance;
      bestS = s;
      bestL = p.barycentric;
    }
  }
  ManifoldProjection out;
  out.simplex = bestS;
  const Eigen::VectorXd w = bestL.tail(n);
  out.weights = w.cast<float>();
  out.radius = static_cast<float>(std::clamp(w.sum(), 0.0, 1.0));
  out.onManifold = pointOnSimplex(bestS, out.weights);
  out.error = (c - out.onManifold).norm();
  out.point = controlPoint(bestS, w);
  Eigen::Index arg = 0;
  if (w.maxCoeff(&arg) > 0) out.nearestDirection = data_.simplices(static_cast<int>(arg), bestS);
  return out;
}

Eigen::VectorXf ExpressionManifold::pointOnSimplex(int s, const Eigen::VectorXf& w) const {
  assert(s >= 0 && s < numSimplices() && w.size() == data_.dimension);
  Eigen::VectorXf p = data_.neutral;
  for (int i = 0; i < data_.dimension; ++i) p += w(i) * data_.directions.col(data_.simplices(i, s));
  return p;
}

std::vector<DimensionalityRow> dimensionalityStudy(const Eigen::MatrixXf& samples,
                                                   const DominantDirections& directions,
                                                   int maxDimension,
                                                   const SimplexFanOptions& options) {
  std::vector<DimensionalityRow> rows;
  for (int n = 1; n <= maxDimension; ++n) {
    DimensionalityRow row;
    row.dimension = n;
    auto fan = buildSimplexFan(directions, n, options);
    if (!fan) {
      row.reason = fan.error().message;
      rows.push_back(row);
      continue;
    }
    const ExpressionManifold manifold(std::move(*fan));
    std::vector<double> errors(static_cast<size_t>(samples.cols()));
    for (Eigen::Index k = 0; k < samples.cols(); ++k) errors[k] = manifold.project(samples.col(k)).error;
    row.available = true;
    row.numSimplices = manifold.numSimplices();
    if (!errors.empty()) {
      double sum = 0;
      for (double e : errors) sum += e;
      row.meanError = sum / errors.size();
      std::sort(errors.begin(), errors.end());
      // Nearest-rank percentile.
      const size_t rank = static_cast<size_t>(std::ceil(0.98 * errors.size()));
      row.p98Error = errors[std::clamp<size_t>(rank, 1, errors.size()) - 1];
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace mimic::analysis
