#include "avatar/learning/variability.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace mimic::avatar {

CommandPerturbation recoverCommandPerturbation(const HammersteinModel& model, const StepRecord& r,
                                               double minCommandFraction) {
  const int n = static_cast<int>(r.y.size());
  const int h = std::clamp(r.history, 1, n);
  CommandPerturbation out;
  out.amplitude = r.amplitude;
  out.delta.assign(n, 0.0);
  out.eNominal.assign(n, 0.0);
  std::vector<double> vNom(n);
  auto Y = [&](int i) { return r.y[std::max(i, 0)]; };
  for (int k = 0; k < n; ++k) {
    out.eNominal[k] = r.u[k] - Y(k - 1);
    vNom[k] = model.n(out.eNominal[k]);
  }
  // Unknowns v[h-1 .. n-2]; equations for y[h .. n-1].
  const int m = n - h;
  if (m <= 0) return out;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd rhs(m), v0(m);
  for (int row = 0; row < m; ++row) {
    const int k = h + row;
    double rk = Y(k) - Y(k - 1);
    for (int i = 1; i < model.p(); ++i) rk -= model.alpha[i - 1] * (Y(k - i) - Y(k - i - 1));
    for (int j = 1; j <= model.q(); ++j) {
      const int idx = k - j;  // v index
      const int col = idx - (h - 1);
      if (col >= 0)
        B(row, col) += model.b[j - 1];
      else
        rk -= model.b[j - 1] * vNom[std::max(idx, 0)];
    }
    rhs(row) = rk;
    v0(row) = vNom[h - 1 + row];
  }
  double bb = 0;
  for (double b : model.b) bb += b * b;
  const double ridge = 1e-10 * std::max(bb, 1e-12);
  Eigen::MatrixXd A = B.transpose() * B;
  A.diagonal().array() += ridge;
  const Eigen::VectorXd v = A.ldlt().solve(B.transpose() * rhs + ridge * v0);
  for (int col = 0; col < m; ++col) {
    const int k = h - 1 + col;
    // A v beyond N's range has no exact preimage: clamp (an outlier, not a measurement).
    out.delta[k] = std::clamp(model.n.inverse(v(col)) - out.eNominal[k], -3.0 * r.amplitude,
                              3.0 * r.amplitude);
  }
  // Statistics over the active part of the transition.
  const int s0 = std::clamp(r.switchIndex, h - 1, n), s1 = std::clamp(r.settleIndex, s0, n);
  if (s1 - s0 >= 2) {
    double mean = 0, sq = 0;
    for (int k = s0; k < s1; ++k) mean += out.delta[k];
    mean /= (s1 - s0);
    for (int k = s0; k < s1; ++k) sq += (out.delta[k] - mean) * (out.delta[k] - mean);
    out.stdDelta = std::sqrt(sq / (s1 - s0 - 1));
  }
  for (int k = std::max(r.switchIndex, h - 1); k < n; ++k) {
    if (std::abs(out.eNominal[k]) < minCommandFraction * r.amplitude) break;
    out.normalized.push_back(std::clamp(out.delta[k] / out.eNominal[k], -3.0, 3.0));
  }
  return out;
}

NoiseAmplitudeFit fitNoiseVsAmplitude(std::span<const double> x, std::span<const double> y) {
  NoiseAmplitudeFit f;
  const size_t n = std::min(x.size(), y.size());
  f.transitions = static_cast<int>(n);
  if (n < 3) return f;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx <= 0) return f;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  f.correlation = syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
  const double r2 = f.correlation * f.correlation;
  f.tStatistic = r2 < 1 ? f.correlation * std::sqrt((n - 2) / (1 - r2)) : INFINITY;
  f.growsLinearly = f.slope > 0 && f.tStatistic > 2.0;
  return f;
}

}  // namespace mimic::avatar
