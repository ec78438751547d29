#include "analysis/manifold/dominant_directions.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <string>

#include "analysis/manifold/convex_hull.h"

namespace mimic::analysis {

int chooseNeutral(const Eigen::MatrixXf& samples, double candidateFraction) {
  const Eigen::Index n = samples.cols();
  assert(n >= 1 && candidateFraction > 0 && candidateFraction <= 1);
  Eigen::VectorXf median(samples.rows());
  std::vector<float> row(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    for (Eigen::Index k = 0; k < n; ++k) row[k] = samples(i, k);
    std::nth_element(row.begin(), row.begin() + n / 2, row.end());
    median(i) = row[n / 2];
  }
  std::vector<int> idx(static_cast<size_t>(n));
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<float> dist(static_cast<size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) dist[k] = (samples.col(k) - median).norm();
  const size_t m = std::max<size_t>(1, static_cast<size_t>(std::ceil(candidateFraction * n)));
  std::partial_sort(idx.begin(), idx.begin() + m, idx.end(),
                    [&](int a, int b) { return dist[a] < dist[b]; });
  int best = idx[0];
  double bestSum = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < m; ++i) {
    double s = 0;
    for (size_t j = 0; j < m; ++j) s += (samples.col(idx[i]) - samples.col(idx[j])).norm();
    if (s < bestSum) bestSum = s, best = idx[i];
  }
  return best;
}

namespace {

double angleBetween(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));  // unit vectors
}

}  // namespace

core::Result<DominantDirections> findDominantDirections(const Eigen::MatrixXf& samples,
                                                        const DominantDirectionOptions& o) {
  const int na = static_cast<int>(samples.rows());
  const int n = static_cast<int>(samples.cols());
  const int d = std::min(o.hullDims, na);
  if (d < 1 || n < d + 2)
    return core::fail("dominant directions: need at least " + std::to_string(d + 2) +
                      " corpus frames, got " + std::to_string(n));
  DominantDirections out;
  out.neutralIndex = o.neutralIndex >= 0 ? o.neutralIndex : chooseNeutral(samples, o.neutralCandidateFraction);
  if (out.neutralIndex >= n)
    return core::fail("dominant directions: neutral index " + std::to_string(out.neutralIndex) +
                      " is outside the corpus of " + std::to_string(n) + " frames");
  out.neutral = samples.col(out.neutralIndex);
  const Eigen::MatrixXf centred = samples.colwise() - out.neutral;

  // 1. Hull samples on the first d dimensions, with weights.
  std::vector<int> hull;
  std::vector<double> weight;
  if (o.hullMethod == HullMethod::kQhull && d >= 2) {
    auto h = convexHull(centred.topRows(d).cast<double>());
    if (!h) return core::fail("dominant directions: " + h.error().message);
    hull = h->vertices;
    weight.assign(hull.size(), 1.0);
  } else {
    const std::vector<int> counts = extremePointCounts(centred.topRows(d), o.numProjections, o.seed);
    for (int k = 0; k < n; ++k)
      if (counts[k] > 0) hull.push_back(k), weight.push_back(counts[k]);
  }
  // The neutral itself can be a hull vertex only in a degenerate cloud; it has no direction.
  std::vector<Eigen::VectorXd> unit;
  std::vector<int> kept;
  std::vector<double> keptWeight;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::VectorXd v = centred.col(hull[i]).cast<double>();
    if (v.norm() <= 1e-9) continue;
    unit.push_back(v.normalized());
    kept.push_back(hull[i]);
    keptWeight.push_back(weight[i]);
  }
  out.hullVertices = kept;
  if (kept.empty()) return core::fail("dominant directions: the corpus has no extreme frame");

  // 2. Mean-shift of the unit directions (on the sphere: weighted mean, renormalised).
  const double h2 = 2.0 * o.bandwidthRad * o.bandwidthRad;
  std::vector<Eigen::VectorXd> mode = unit;
  for (auto& x : mode) {
    for (int it = 0; it < 100; ++it) {
      Eigen::VectorXd m = Eigen::VectorXd::Zero(x.size());
      for (size_t j = 0; j < unit.size(); ++j) {
        const double t = angleBetween(x, unit[j]);
        m += keptWeight[j] * std::exp(-t * t / h2) * unit[j];
      }
      if (m.norm() < 1e-12) break;
      m.normalize();
      const double moved = angleBetween(x, m);
      x = m;
      if (moved < 1e-6) break;
    }
  }
  // 3. Group samples whose modes coincide.
  std::vector<int> group(mode.size(), -1);
  std::vector<Eigen::VectorXd> groupMode;
  for (size_t i = 0; i < mode.size(); ++i) {
    for (size_t g = 0; g < groupMode.size() && group[i] < 0; ++g)
      if (angleBetween(mode[i], groupMode[g]) < 0.5 * o.bandwidthRad) group[i] = static_cast<int>(g);
    if (group[i] < 0) {
      group[i] = static_cast<int>(groupMode.size());
      groupMode.push_back(mode[i]);
    }
  }
  const double total = std::accumulate(keptWeight.begin(), keptWeight.end(), 0.0);
  struct Dir {
    Eigen::VectorXf vector;
    double weight;
  };
  std::vector<Dir> dirs;
  for (size_t g = 0; g < groupMode.size(); ++g) {
    double w = 0, reach = 0;
    for (size_t i = 0; i < mode.size(); ++i)
      if (group[i] == static_cast<int>(g)) {
        w += keptWeight[i];
        reach = std::max(reach, centred.col(kept[i]).cast<double>().dot(groupMode[g]));
      }
    if (w < o.minModeWeight * total) continue;
    // The representative is the weighted mean of the group's most extreme members (reaching
    // at least kExtremeFraction of the furthest along the mode): hull vertices of lower
    // intensity (frequent with exact hulls in 8D) would shorten the direction.
    constexpr double kExtremeFraction = 0.9;
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(na);
    double wx = 0;
    for (size_t i = 0; i < mode.size(); ++i)
      if (group[i] == static_cast<int>(g)) {
        const Eigen::VectorXd v = centred.col(kept[i]).cast<double>();
        if (v.dot(groupMode[g]) < kExtremeFraction * reach) continue;
        sum += keptWeight[i] * v;
        wx += keptWeight[i];
      }
    dirs.push_back({(sum / wx).cast<float>(), w});
  }
  if (dirs.empty()) return core::fail("dominant directions: every hull mode was below the weight threshold");
  std::stable_sort(dirs.begin(), dirs.end(), [](const Dir& a, const Dir& b) { return a.weight > b.weight; });
  out.directions.resize(na, static_cast<Eigen::Index>(dirs.size()));
  out.weights.resize(static_cast<Eigen::Index>(dirs.size()));
  for (size_t k = 0; k < dirs.size(); ++k) {
    out.directions.col(k) = dirs[k].vector;
    out.weights(k) = static_cast<float>(dirs[k].weight / total);
    Eigen::Index closest;
    (centred.colwise() - dirs[k].vector).colwise().squaredNorm().minCoeff(&closest);
    out.representative.push_back(static_cast<int>(closest));
  }
  return out;
}

}  // namespace mimic::analysis
