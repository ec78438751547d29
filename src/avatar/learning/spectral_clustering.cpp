#include "avatar/learning/spectral_clustering.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "avatar/motion/motion_rng.h"

namespace mimic::avatar {

namespace {

// Lloyd's k-means with k-means++ seeding; returns labels and inertia.
double kmeans(const Eigen::MatrixXd& X, int k, MotionRng& rng, std::vector<int>& labels) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixXd C(k, X.cols());
  C.row(0) = X.row(static_cast<Eigen::Index>(rng.uniform() * n) % n);
  Eigen::VectorXd d2(n);
  for (int c = 1; c < k; ++c) {
    for (Eigen::Index i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int j = 0; j < c; ++j) best = std::min(best, (X.row(i) - C.row(j)).squaredNorm());
      d2(i) = best;
    }
    const double total = d2.sum();
    Eigen::Index pick = 0;
    if (total > 0) {
      double r = rng.uniform() * total;
      for (pick = 0; pick + 1 < n && (r -= d2(pick)) > 0; ++pick) {
      }
    }
    C.row(c) = X.row(pick);
  }
  labels.assign(n, 0);
  double inertia = 0;
  for (int it = 0; it < 100; ++it) {
    bool changed = false;
    inertia = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      int best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (int j = 0; j < k; ++j) {
        const double d = (X.row(i) - C.row(j)).squaredNorm();
        if (d < bd) {
          bd = d;
          best = j;
        }
      }
      inertia += bd;
      if (labels[i] != best || it == 0) changed = changed || labels[i] != best;
      labels[i] = best;
    }
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k, X.cols());
    std::vector<int> count(k, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      sum.row(labels[i]) += X.row(i);
      ++count[labels[i]];
    }
    for (int j = 0; j < k; ++j)
      if (count[j] > 0) C.row(j) = sum.row(j) / count[j];
    if (!changed && it > 0) break;
  }
  return inertia;
}

}  // namespace

SpectralResult spectralCluster(const Eigen::MatrixXd& affinity, const SpectralOptions& o) {
  const Eigen::Index n = affinity.rows();
  assert(n >= 2 && affinity.cols() == n);
  Eigen::MatrixXd W = affinity.cwiseAbs();
  W.diagonal().setZero();
  W = (0.5 * (W + W.transpose())).eval();  // eval: no transpose aliasing
  if (o.nearestNeighbours > 0 && o.nearestNeighbours < n - 1) {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
    std::vector<std::pair<double, Eigen::Index>> row;
    for (Eigen::Index i = 0; i < n; ++i) {
      row.clear();
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != i) row.push_back({W(i, j), j});
      std::partial_sort(row.begin(), row.begin() + o.nearestNeighbours, row.end(),
                        [](const auto& a, const auto& b) {
                          return a.first > b.first || (a.first == b.first && a.second < b.second);
                        });
      for (int q = 0; q < o.nearestNeighbours; ++q) K(i, row[q].second) = row[q].first;
    }
    W = K.cwiseMax(K.transpose()).eval();  // keep an edge if either end chose it
  }
  Eigen::VectorXd dinv = W.rowwise().sum();
  for (Eigen::Index i = 0; i < n; ++i) dinv(i) = dinv(i) > 0 ? 1.0 / std::sqrt(dinv(i)) : 0.0;
  const Eigen::MatrixXd L =
      Eigen::MatrixXd::Identity(n, n) - dinv.asDiagonal() * W * dinv.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(L);
  const Eigen::VectorXd lambda = eig.eigenvalues();  // ascending

  SpectralResult res;
  const int kMax = static_cast<int>(std::min<Eigen::Index>(o.kMax, n - 1));
  const int kMin = std::clamp(o.kMin, 1, std::max(1, kMax));
  for (int i = 0; i <= kMax && i < n; ++i) res.eigenvalues.push_back(lambda(i));
  if (o.kFixed > 0) {
    res.k = static_cast<int>(std::min<Eigen::Index>(o.kFixed, n));
  } else {
    res.k = kMin;
    double best = -1;
    for (int k = kMin; k <= kMax; ++k) {
      const double gap = lambda(k) - lambda(k - 1);
      if (gap > best) {
        best = gap;
        res.k = k;
      }
    }
  }
  res.eigengap = res.k < n ? lambda(res.k) - lambda(res.k - 1) : 0.0;

  Eigen::MatrixXd U = eig.eigenvectors().leftCols(res.k);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double norm = U.row(i).norm();
    if (norm > 0) U.row(i) /= norm;
  }
  MotionRng rng(o.seed);
  double bestInertia = std::numeric_limits<double>::infinity();
  std::vector<int> labels;
  for (int r = 0; r < std::max(1, o.restarts); ++r) {
    const double inertia = kmeans(U, res.k, rng, labels);
    if (inertia < bestInertia - 1e-12) {
      bestInertia = inertia;
      res.labels = labels;
    }
  }
  // Renumber by first appearance.
  std::vector<int> map(res.k, -1);
  int next = 0;
  for (int& l : res.labels) {
    if (map[l] < 0) map[l] = next++;
    l = map[l];
  }
  res.k = next;
  return res;
}

Eigen::MatrixXd synchronyAffinity(std::span<const Eigen::MatrixXd> signals) {
  assert(!signals.empty());
  const Eigen::Index m = signals[0].cols();
  Eigen::MatrixXd sxy = Eigen::MatrixXd::Zero(m, m), sx = Eigen::MatrixXd::Zero(m, m),
                  sxx = Eigen::MatrixXd::Zero(m, m), cnt = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd d(m);
  for (const Eigen::MatrixXd& s : signals) {
    for (Eigen::Index k = 1; k < s.rows(); ++k) {
      d = s.row(k) - s.row(k - 1);
      for (Eigen::Index i = 0; i < m; ++i) {
        if (!std::isfinite(d(i))) continue;
        for (Eigen::Index j = 0; j < m; ++j) {
          if (!std::isfinite(d(j))) continue;
          sxy(i, j) += d(i) * d(j);
          sx(i, j) += d(i);  // sum of x over rows valid for (i, j)
          sxx(i, j) += d(i) * d(i);
          cnt(i, j) += 1;
        }
      }
    }
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j) {
      const double n = cnt(i, j);
      if (n < 3 || i == j) continue;
      const double cov = sxy(i, j) - sx(i, j) * sx(j, i) / n;
      const double vi = sxx(i, j) - sx(i, j) * sx(i, j) / n;
      const double vj = sxx(j, i) - sx(j, i) * sx(j, i) / n;
      if (vi > 0 && vj > 0) A(i, j) = std::abs(cov / std::sqrt(vi * vj));
    }
  return A;
}

}  // namespace mimic::avatar
