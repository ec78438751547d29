#include "analysis/manifold/angle_tsp.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace mimic::analysis {

namespace {

Tour canonical(const Eigen::MatrixXd& cost, std::vector<int> order) {
  const auto zero = std::find(order.begin(), order.end(), 0);
  std::rotate(order.begin(), zero, order.end());
  if (order.size() > 2 && order[1] > order.back()) std::reverse(order.begin() + 1, order.end());
  Tour t;
  t.cost = tourCost(cost, order);
  t.order = std::move(order);
  return t;
}

// Applies improving 2-opt and Or-opt (segments of 1-3 cities, both orientations) moves until
// none improves by more than a relative 1e-12.
void localSearch(const Eigen::MatrixXd& c, std::vector<int>& t) {
  const int n = static_cast<int>(t.size());
  if (n < 4) return;
  const double eps = 1e-12 * std::max(1.0, c.maxCoeff());
  bool improved = true;
  while (improved) {
    improved = false;
    // 2-opt: reverse t[i+1..j].
    for (int i = 0; i < n - 1 && !improved; ++i)
      for (int j = i + 2; j < n && !improved; ++j) {
        const int a = t[i], b = t[i + 1], d = t[j], e = t[(j + 1) % n];
        if (a == e) continue;
        if (c(a, d) + c(b, e) < c(a, b) + c(d, e) - eps) {
          std::reverse(t.begin() + i + 1, t.begin() + j + 1);
          improved = true;
        }
      }
    if (improved) continue;
    // Or-opt: move segment t[i..i+len-1] between t[j] and t[j+1], maybe reversed.
    for (int len = 1; len <= 3 && !improved; ++len)
      for (int i = 0; i < n && !improved; ++i) {
        std::vector<int> seg(len);
        for (int k = 0; k < len; ++k) seg[k] = t[(i + k) % n];
        const int prev = t[(i + n - 1) % n], next = t[(i + len) % n];
        if (len + 2 > n) continue;
        const double removeGain = c(prev, seg.front()) + c(seg.back(), next) - c(prev, next);
        // Remaining cycle, starting after the segment.
        std::vector<int> rest;
        for (int k = 0; k < n - len; ++k) rest.push_back(t[(i + len + k) % n]);
        for (int j = 0; j + 1 < static_cast<int>(rest.size()) && !improved; ++j) {
          const int p = rest[j], q = rest[j + 1];
          const double fwd = c(p, seg.front()) + c(seg.back(), q) - c(p, q);
          const double rev = c(p, seg.back()) + c(seg.front(), q) - c(p, q);
          if (std::min(fwd, rev) < removeGain - eps) {
            std::vector<int> nt(rest.begin(), rest.begin() + j + 1);
            if (rev < fwd) std::reverse(seg.begin(), seg.end());
            nt.insert(nt.end(), seg.begin(), seg.end());
            nt.insert(nt.end(), rest.begin() + j + 1, rest.end());
            t = std::move(nt);
            improved = true;
          }
        }
      }
  }
}

}  // namespace

Eigen::MatrixXd angleMatrix(const Eigen::MatrixXf& directions) {
  const Eigen::Index n = directions.cols();
  Eigen::MatrixXd u = directions.cast<double>();
  for (Eigen::Index i = 0; i < n; ++i) {
    assert(u.col(i).norm() > 0 && "angleMatrix: zero direction");
    u.col(i).normalize();
  }
  const Eigen::MatrixXd dots = u.transpose() * u;
  Eigen::MatrixXd a(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      a(i, j) = i == j ? 0.0 : std::acos(std::clamp(dots(i, j), -1.0, 1.0));
  return a;
}

double tourCost(const Eigen::MatrixXd& cost, const std::vector<int>& order) {
  double s = 0;
  const size_t n = order.size();
  if (n < 2) return 0;
  for (size_t k = 0; k < n; ++k) s += cost(order[k], order[(k + 1) % n]);
  return s;
}

Tour solveTspHeuristic(const Eigen::MatrixXd& cost, uint64_t seed, int kicks) {
  const int n = static_cast<int>(cost.rows());
  assert(n >= 1 && cost.cols() == n);
  std::vector<int> best(n);
  std::iota(best.begin(), best.end(), 0);
  if (n <= 3) return canonical(cost, best);
  double bestCost = std::numeric_limits<double>::infinity();
  for (int start = 0; start < n; ++start) {
    std::vector<int> t{start};
    std::vector<bool> used(n, false);
    used[start] = true;
    for (int k = 1; k < n; ++k) {
      int next = -1;
      for (int j = 0; j < n; ++j)
        if (!used[j] && (next < 0 || cost(t.back(), j) < cost(t.back(), next))) next = j;
      used[next] = true;
      t.push_back(next);
    }
    localSearch(cost, t);
    const double c = tourCost(cost, t);
    if (c < bestCost) bestCost = c, best = t;
  }
  if (n >= 8) {
    std::mt19937_64 rng(seed);
    const int iterations = kicks < 0 ? 20 * n : kicks;
    for (int it = 0; it < iterations; ++it) {
      // Double bridge: cut into A B C D, reconnect as A C B D.
      std::uniform_int_distribution<int> pick(1, n - 1);
      int cuts[3] = {pick(rng), pick(rng), pick(rng)};
      std::sort(cuts, cuts + 3);
      if (cuts[0] == cuts[1] || cuts[1] == cuts[2]) continue;
      std::vector<int> t(best.begin(), best.begin() + cuts[0]);
      t.insert(t.end(), best.begin() + cuts[1], best.begin() + cuts[2]);
      t.insert(t.end(), best.begin() + cuts[0], best.begin() + cuts[1]);
      t.insert(t.end(), best.begin() + cuts[2], best.end());
      localSearch(cost, t);
      const double c = tourCost(cost, t);
      if (c < bestCost - 1e-12) bestCost = c, best = t;
    }
  }
  return canonical(cost, best);
}

Tour solveTspExact(const Eigen::MatrixXd& cost) {
  const int n = static_cast<int>(cost.rows());
  assert(n >= 1 && n <= 16 && "solveTspExact: Held-Karp is for n <= 16");
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n <= 3) return canonical(cost, order);
  // dp[S][j]: cheapest path from city 0 through set S (of cities 1..n-1) ending at j in S.
  const int m = n - 1;
  const size_t full = size_t{1} << m;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dp(full * m, inf);
  std::vector<int8_t> parent(full * m, -1);
  for (int j = 0; j < m; ++j) dp[(size_t{1} << j) * m + j] = cost(0, j + 1);
  for (size_t s = 1; s < full; ++s)
    for (int j = 0; j < m; ++j) {
      if (!(s & (size_t{1} << j))) continue;
      const double here = dp[s * m + j];
      if (here == inf) continue;
      for (int k = 0; k < m; ++k) {
        if (s & (size_t{1} << k)) continue;
        const size_t t = s | (size_t{1} << k);
        const double v = here + cost(j + 1, k + 1);
        if (v < dp[t * m + k]) dp[t * m + k] = v, parent[t * m + k] = static_cast<int8_t>(j);
      }
    }
  double best = inf;
  int last = 0;
  for (int j = 0; j < m; ++j) {
    const double v = dp[(full - 1) * m + j] + cost(j + 1, 0);
    if (v < best) best = v, last = j;
  }
  std::vector<int> rev;
  size_t s = full - 1;
  for (int j = last; j >= 0;) {
    rev.push_back(j + 1);
    const int p = parent[s * m + j];
    s &= ~(size_t{1} << j);
    j = p;
  }
  order.assign(1, 0);
  order.insert(order.end(), rev.rbegin(), rev.rend());
  return canonical(cost, order);
}

}  // namespace mimic::analysis
