#include "avatar/learning/hammerstein_identification.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mimic::avatar {

// ---------------------------------------------------------------------------------------------
// Records

StepRecord toStepRecord(const Transition& t, bool restStart) {
  StepRecord r;
  r.y = t.y;
  if (restStart)
    for (int k = 0; k <= t.switchIndex && k < static_cast<int>(r.y.size()); ++k)
      r.y[k] = t.startValue;
  r.u.assign(t.y.size(), t.startValue);
  for (size_t k = t.switchIndex; k < r.u.size(); ++k) r.u[k] = t.targetValue;
  r.history = t.switchIndex + 1;
  r.switchIndex = t.switchIndex;
  r.settleIndex = t.settleIndex;
  r.amplitude = std::max(std::abs(t.amplitude()), 1e-9);
  return r;
}

double simulationRms(const HammersteinModel& model, std::span<const StepRecord> records) {
  double sum = 0;
  size_t count = 0;
  std::vector<double> sim;
  for (const StepRecord& r : records) {
    sim.resize(r.y.size());
    simulateClosedLoop(model, r.u, r.y, r.history, sim);
    for (size_t k = r.history; k < r.y.size(); ++k) {
      const double d = (sim[k] - r.y[k]) / r.amplitude;
      sum += std::isfinite(d) ? d * d : 1e6;
      ++count;
    }
  }
  return count ? std::sqrt(sum / count) : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Identification

namespace {

// Equation-error rows: dy[k] explained by dy[k-i] (i < p) and e[k-j] (j <= q), weighted by
// 1 / amplitude so every transition counts the same whatever its size.
struct Rows {
  Eigen::VectorXd target;             // w dy[k]
  Eigen::MatrixXd dyLags;             // w dy[k-i]
  std::vector<Eigen::VectorXd> eLag;  // e[k-j] (unweighted: goes through N)
  Eigen::VectorXd w;
};

Rows buildRows(std::span<const StepRecord> records, int p, int q) {
  const int k0 = std::max(p, q + 1);
  Eigen::Index n = 0;
  for (const StepRecord& r : records) n += std::max<Eigen::Index>(0, r.y.size() - k0);
  Rows rows;
  rows.target.resize(n);
  rows.dyLags.resize(n, p - 1);
  rows.eLag.assign(q, Eigen::VectorXd(n));
  rows.w.resize(n);
  Eigen::Index row = 0;
  for (const StepRecord& r : records) {
    const double w = 1.0 / r.amplitude;
    for (int k = k0; k < static_cast<int>(r.y.size()); ++k, ++row) {
      rows.w(row) = w;
      rows.target(row) = w * (r.y[k] - r.y[k - 1]);
      for (int i = 1; i < p; ++i) rows.dyLags(row, i - 1) = w * (r.y[k - i] - r.y[k - i - 1]);
      for (int j = 1; j <= q; ++j) rows.eLag[j - 1](row) = r.u[k - j] - r.y[k - j - 1];
    }
  }
  return rows;
}

Eigen::VectorXd basisColumn(const Rows& rows, int j, int m, std::span<const double> scales) {
  Eigen::VectorXd col(rows.w.size());
  for (Eigen::Index r = 0; r < col.size(); ++r)
    col(r) = rows.w(r) * StaticNonlinearity::basis(m, rows.eLag[j](r), scales);
  return col;
}

Eigen::VectorXd solveLs(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
  return X.colPivHouseholderQr().solve(y);
}

// Non-negative least squares for a handful of columns: the best all-non-negative solution over
// every subset of active columns (exact for M <= kMaxBasis).
Eigen::VectorXd nnlsSmall(const Eigen::MatrixXd& Z, const Eigen::VectorXd& r) {
  const int M = static_cast<int>(Z.cols());
  Eigen::VectorXd best = Eigen::VectorXd::Zero(M);
  double bestCost = r.squaredNorm();
  for (int mask = 1; mask < (1 << M); ++mask) {
    std::vector<int> cols;
    for (int m = 0; m < M; ++m)
      if (mask & (1 << m)) cols.push_back(m);
    Eigen::MatrixXd sub(Z.rows(), cols.size());
    for (size_t i = 0; i < cols.size(); ++i) sub.col(i) = Z.col(cols[i]);
    const Eigen::VectorXd c = solveLs(sub, r);
    if ((c.array() < 0).any()) continue;
    const double cost = (sub * c - r).squaredNorm();
    if (cost < bestCost) {
      bestCost = cost;
      best.setZero();
      for (size_t i = 0; i < cols.size(); ++i) best(cols[i]) = c(i);
    }
  }
  return best;
}

// Puts c on the simplex (sum 1) and moves the gain into b; the model is unchanged.
void normalise(HammersteinModel& m) {
  double s = 0;
  for (double c : m.n.coeffs) s += c;
  if (!(s > 0)) {
    std::fill(m.n.coeffs.begin(), m.n.coeffs.end(), 0.0);
    m.n.coeffs[0] = 1.0;
    return;
  }
  for (double& c : m.n.coeffs) c /= s;
  for (double& b : m.b) b *= s;
}

double equationCost(const Rows& rows, const HammersteinModel& m) {
  Eigen::VectorXd pred = Eigen::VectorXd::Zero(rows.target.size());
  for (int i = 1; i < m.p(); ++i) pred += m.alpha[i - 1] * rows.dyLags.col(i - 1);
  for (Eigen::Index r = 0; r < pred.size(); ++r)
    for (int j = 1; j <= m.q(); ++j) pred(r) += rows.w(r) * m.b[j - 1] * m.n(rows.eLag[j - 1](r));
  return (rows.target - pred).squaredNorm();
}

// Step 1-3: over-parameterised LS, rank-1 separation, alternating LS (c >= 0).
HammersteinModel fitEquationError(const Rows& rows, int p, int q, std::vector<double> scales,
                                  int iterations, int* itersUsed) {
  const int M = static_cast<int>(scales.size()) + 1;
  HammersteinModel m;
  m.alpha.assign(p - 1, 0.0);
  m.b.assign(q, 0.0);
  m.n.scales = scales;
  m.n.coeffs.assign(M, 0.0);
  const Eigen::Index n = rows.target.size();
  std::vector<std::vector<Eigen::VectorXd>> G(q, std::vector<Eigen::VectorXd>(M));
  for (int j = 0; j < q; ++j)
    for (int k = 0; k < M; ++k) G[j][k] = basisColumn(rows, j, k, scales);

  Eigen::MatrixXd X(n, (p - 1) + q * M);
  X.leftCols(p - 1) = rows.dyLags;
  for (int j = 0; j < q; ++j)
    for (int k = 0; k < M; ++k) X.col(p - 1 + j * M + k) = G[j][k];
  const Eigen::VectorXd theta = solveLs(X, rows.target);
  for (int i = 0; i < p - 1; ++i) m.alpha[i] = theta(i);
  Eigen::MatrixXd Theta(q, M);  // Theta(j, k) = b_j c_k
  for (int j = 0; j < q; ++j)
    for (int k = 0; k < M; ++k) Theta(j, k) = theta(p - 1 + j * M + k);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Theta, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::VectorXd bv = svd.singularValues()(0) * svd.matrixU().col(0);
  Eigen::VectorXd cv = svd.matrixV().col(0);
  if (cv.sum() < 0) {
    cv = -cv;
    bv = -bv;
  }
  for (int j = 0; j < q; ++j) m.b[j] = bv(j);
  for (int k = 0; k < M; ++k) m.n.coeffs[k] = std::max(0.0, cv(k));
  normalise(m);

  double cost = equationCost(rows, m);
  int it = 0;
  for (; it < iterations && M > 1; ++it) {
    // (a) N fixed: alpha, b by linear LS.
    Eigen::MatrixXd Xa(n, (p - 1) + q);
    Xa.leftCols(p - 1) = rows.dyLags;
    for (int j = 0; j < q; ++j) {
      Eigen::VectorXd col = Eigen::VectorXd::Zero(n);
      for (int k = 0; k < M; ++k) col += m.n.coeffs[k] * G[j][k];
      Xa.col(p - 1 + j) = col;
    }
    const Eigen::VectorXd ab = solveLs(Xa, rows.target);
    // (b) alpha, b fixed: c >= 0 by exact small NNLS.
    Eigen::VectorXd resid = rows.target;
    for (int i = 0; i < p - 1; ++i) resid -= ab(i) * rows.dyLags.col(i);
    Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n, M);
    for (int k = 0; k < M; ++k)
      for (int j = 0; j < q; ++j) Z.col(k) += ab(p - 1 + j) * G[j][k];
    const Eigen::VectorXd c = nnlsSmall(Z, resid);
    HammersteinModel next = m;
    for (int i = 0; i < p - 1; ++i) next.alpha[i] = ab(i);
    for (int j = 0; j < q; ++j) next.b[j] = ab(p - 1 + j);
    for (int k = 0; k < M; ++k) next.n.coeffs[k] = c(k);
    normalise(next);
    const double nextCost = equationCost(rows, next);
    if (!(nextCost <= cost)) break;
    const bool converged = cost - nextCost <= 1e-12 * std::max(cost, 1e-300);
    m = next;
    cost = nextCost;
    if (converged) break;
  }
  if (M == 1) {  // linear: one LS, no separation needed
    Eigen::MatrixXd Xa(n, (p - 1) + q);
    Xa.leftCols(p - 1) = rows.dyLags;
    for (int j = 0; j < q; ++j) Xa.col(p - 1 + j) = G[j][0];
    const Eigen::VectorXd ab = solveLs(Xa, rows.target);
    for (int i = 0; i < p - 1; ++i) m.alpha[i] = ab(i);
    for (int j = 0; j < q; ++j) m.b[j] = ab(p - 1 + j);
    m.n.coeffs = {1.0};
  }
  if (itersUsed) *itersUsed = it;
  return m;
}

// Step 4: Levenberg-Marquardt on the simulation error. Parameters: alpha, beta with b = beta^2
// and rho with c = rho^2 (both non-negative by construction; the c/b scale ambiguity is removed
// after each step). b >= 0 keeps the actuator from first moving against the command: on noisy
// onsets the unconstrained fit buys a few percent of error with such a counter-move.
// perTransition: each record's residuals are scaled by 1/sqrt(its sample count), so the cost is
// the sum over records of their mean squared error (every transition weighs the same, as in the
// held-out evaluation) instead of being dominated by the longest windows.
HammersteinModel refineSimulation(const HammersteinModel& start,
                                  std::span<const StepRecord> records, double maxAmplitude,
                                  int iterations, bool perTransition) {
  const int p1 = start.p() - 1, q = start.q();
  const int M = start.n.isLinear() && start.n.coeffs.size() == 1
                    ? 0
                    : static_cast<int>(start.n.coeffs.size());
  const int P = p1 + q + M;
  auto toModel = [&](const Eigen::VectorXd& th) {
    HammersteinModel m = start;
    for (int i = 0; i < p1; ++i) m.alpha[i] = th(i);
    for (int j = 0; j < q; ++j) m.b[j] = th(p1 + j) * th(p1 + j);
    for (int k = 0; k < M; ++k) m.n.coeffs[k] = th(p1 + q + k) * th(p1 + q + k);
    normalise(m);
    return m;
  };
  auto fromModel = [&](const HammersteinModel& m) {
    Eigen::VectorXd th(P);
    for (int i = 0; i < p1; ++i) th(i) = m.alpha[i];
    for (int j = 0; j < q; ++j) th(p1 + j) = std::sqrt(std::max(m.b[j], 1e-4));
    for (int k = 0; k < M; ++k) th(p1 + q + k) = std::sqrt(std::max(m.n.coeffs[k], 1e-3));
    return th;
  };
  size_t nRes = 0;
  for (const StepRecord& r : records) nRes += r.y.size() - std::min<size_t>(r.history, r.y.size());
  std::vector<double> sim;
  auto residuals = [&](const HammersteinModel& m, Eigen::VectorXd& res) {
    res.resize(static_cast<Eigen::Index>(nRes));
    Eigen::Index i = 0;
    for (const StepRecord& r : records) {
      sim.resize(r.y.size());
      simulateClosedLoop(m, r.u, r.y, r.history, sim);
      const size_t count = r.y.size() - std::min<size_t>(r.history, r.y.size());
      const double w = perTransition && count ? 1.0 / std::sqrt(static_cast<double>(count)) : 1.0;
      for (size_t k = r.history; k < r.y.size(); ++k) {
        const double d = (sim[k] - r.y[k]) / r.amplitude;
        res(i++) = w * (std::isfinite(d) ? std::clamp(d, -1e3, 1e3) : 1e3);
      }
    }
  };
  Eigen::VectorXd th = fromModel(start);
  Eigen::VectorXd r, rTry;
  residuals(toModel(th), r);
  double cost = r.squaredNorm();
  // The floors of beta and rho move the start slightly; an exact non-negative start is kept as
  // the answer when nothing improves on it, a start with negative b is not.
  HammersteinModel best = toModel(th);
  double bestCost = cost;
  if (std::all_of(start.b.begin(), start.b.end(), [](double b) { return b >= 0; })) {
    residuals(start, rTry);
    if (rTry.squaredNorm() < bestCost) {
      best = start;
      bestCost = rTry.squaredNorm();
    }
  }
  double lambda = 1e-3;
  Eigen::MatrixXd J(static_cast<Eigen::Index>(nRes), P);
  for (int it = 0; it < iterations; ++it) {
    for (int k = 0; k < P; ++k) {
      Eigen::VectorXd t2 = th;
      const double h = 1e-6 * std::max(1e-2, std::abs(th(k)));
      t2(k) += h;
      residuals(toModel(t2), rTry);
      J.col(k) = (rTry - r) / h;
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    while (lambda < 1e10) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal().array() += lambda * JtJ.diagonal().array() + 1e-12;
      const Eigen::VectorXd step = A.ldlt().solve(-g);
      const Eigen::VectorXd t2 = th + step;
      const HammersteinModel m2 = toModel(t2);
      residuals(m2, rTry);
      const double c2 = rTry.squaredNorm();
      if (c2 < cost && checkStability(m2, maxAmplitude).stable) {
        improved = cost - c2 > 1e-10 * cost;
        th = t2;
        r = rTry;
        cost = c2;
        if (cost < bestCost) {
          best = m2;
          bestCost = cost;
        }
        lambda = std::max(lambda / 3, 1e-9);
        break;
      }
      lambda *= 4;
    }
    if (!improved) break;
  }
  return best;
}

}  // namespace

core::Result<IdentifyResult> identifyHammerstein(std::span<const StepRecord> records,
                                                 const IdentifyOptions& o) {
  if (o.p < 1 || o.p > kMaxModelOrder || o.q < 1 || o.q > kMaxModelOrder)
    return core::fail("hammerstein: orders p, q must be in 1.." + std::to_string(kMaxModelOrder));
  if (!o.linear && o.scaleFactors.size() + 1 > kMaxBasis)
    return core::fail("hammerstein: at most " + std::to_string(kMaxBasis - 1) + " N scales");
  std::vector<double> amps;
  double maxAmp = 0;
  for (const StepRecord& r : records) {
    amps.push_back(r.amplitude);
    maxAmp = std::max(maxAmp, r.amplitude);
  }
  const Rows rows = buildRows(records, o.p, o.q);
  const int M = o.linear ? 1 : static_cast<int>(o.scaleFactors.size()) + 1;
  const int params = (o.p - 1) + o.q * M;
  if (rows.target.size() < 4 * params)
    return core::fail("hammerstein: " + std::to_string(rows.target.size()) +
                      " equation rows from " + std::to_string(records.size()) +
                      " transitions, need at least " + std::to_string(4 * params));
  std::nth_element(amps.begin(), amps.begin() + amps.size() / 2, amps.end());
  const double medAmp = amps[amps.size() / 2];
  std::vector<double> scales;
  if (!o.linear)
    for (double f : o.scaleFactors) scales.push_back(f * medAmp);

  IdentifyResult res;
  res.model = fitEquationError(rows, o.p, o.q, scales, o.alsIterations, &res.alsIterations);
  res.equationRms = std::sqrt(equationCost(rows, res.model) / rows.target.size());
  res.stability = checkStability(res.model, maxAmp);
  res.simulationRmsLs = res.stability.stable ? simulationRms(res.model, records) : INFINITY;
  if (!res.stability.stable) {
    // An unstable equation-error fit can still seed the refinement from a safe, slow model.
    HammersteinModel safe = res.model;
    std::fill(safe.alpha.begin(), safe.alpha.end(), 0.0);
    std::fill(safe.b.begin(), safe.b.end(), 0.0);
    safe.b[0] = 0.2;
    if (!o.refine || !checkStability(safe, maxAmp).stable)
      return core::fail("hammerstein: equation-error fit is unstable (closed-loop radius " +
                        std::to_string(res.stability.closedLoopRadius) + ")");
    res.model = safe;
  }
  if (o.refine)
    res.model = refineSimulation(res.model, records, maxAmp, o.refineIterations,
                                 o.weightPerTransition);
  res.stability = checkStability(res.model, maxAmp);
  if (!res.stability.stable)
    return core::fail("hammerstein: no stable model (closed-loop radius " +
                      std::to_string(res.stability.closedLoopRadius) + ")");
  res.simulationRms = simulationRms(res.model, records);
  return res;
}

}  // namespace mimic::avatar
