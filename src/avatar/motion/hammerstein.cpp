#include "avatar/motion/hammerstein.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mimic::avatar {

// ---------------------------------------------------------------------------------------------
// Static nonlinearity

double StaticNonlinearity::basis(int m, double e, std::span<const double> scales) {
  return m == 0 ? e : e / (1.0 + std::abs(e) / scales[m - 1]);
}

double StaticNonlinearity::operator()(double e) const {
  double v = coeffs[0] * e;
  for (size_t m = 1; m < coeffs.size(); ++m)
    v += coeffs[m] * e / (1.0 + std::abs(e) / scales[m - 1]);
  return v;
}

double StaticNonlinearity::derivative(double e) const {
  double d = coeffs[0];
  for (size_t m = 1; m < coeffs.size(); ++m) {
    const double den = 1.0 + std::abs(e) / scales[m - 1];
    d += coeffs[m] / (den * den);
  }
  return d;
}

double StaticNonlinearity::supremum() const {
  if (coeffs[0] > 0) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (size_t m = 1; m < coeffs.size(); ++m) s += coeffs[m] * scales[m - 1];
  return s;
}

bool StaticNonlinearity::isLinear() const {
  for (size_t m = 1; m < coeffs.size(); ++m)
    if (coeffs[m] != 0) return false;
  return true;
}

double StaticNonlinearity::inverse(double v) const {
  const double sign = v < 0 ? -1.0 : 1.0;
  double target = std::abs(v);
  const double sup = supremum();
  if (target >= sup) target = sup * (1 - 1e-9);
  double lo = 0, hi = std::max(target, 1e-12);
  for (int i = 0; i < 200 && (*this)(hi) < target; ++i) hi *= 2;
  double e = 0.5 * (lo + hi);
  for (int i = 0; i < 100; ++i) {  // safeguarded Newton
    const double f = (*this)(e)-target;
    if (std::abs(f) <= 1e-15 * std::max(1.0, target)) break;
    (f > 0 ? hi : lo) = e;
    const double d = derivative(e);
    double next = d > 0 ? e - f / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    e = next;
  }
  return sign * e;
}

std::vector<double> HammersteinModel::a() const {
  // (1 - q^-1)(1 - sum alpha_i q^-i) = 1 - sum a_i q^-i
  std::vector<double> a(p(), 0.0);
  a[0] = 1.0;
  for (int i = 1; i < p(); ++i) {
    a[i - 1] += alpha[i - 1];
    a[i] -= alpha[i - 1];
  }
  return a;
}

HammersteinModel rescaledModel(HammersteinModel model, double s) {
  for (double& v : model.n.scales) v *= s;
  return model;
}

// ---------------------------------------------------------------------------------------------
// Simulation

void simulateClosedLoop(const HammersteinModel& model, std::span<const double> u,
                        std::span<const double> y, int history, std::span<double> out,
                        std::span<const double> noise) {
  const int n = static_cast<int>(u.size());
  std::vector<double> v(n);
  auto Y = [&](int i) { return out[std::max(i, 0)]; };
  auto V = [&](int i) { return v[std::max(i, 0)]; };
  for (int k = 0; k < n; ++k) {
    if (k < history) {
      out[k] = y[k];
    } else {
      double yk = out[k - 1];
      for (int i = 1; i < model.p(); ++i) yk += model.alpha[i - 1] * (Y(k - i) - Y(k - i - 1));
      for (int j = 1; j <= model.q(); ++j) yk += model.b[j - 1] * V(k - j);
      out[k] = yk;
    }
    const double e = (u[k] - Y(k - 1)) * (noise.empty() ? 1.0 : 1.0 + noise[k]);
    v[k] = model.n(e);
  }
}


// ---------------------------------------------------------------------------------------------
// Stability

namespace {

double polynomialRadius(const std::vector<double>& coef) {  // 1 + c1 z^-1 + ... + cD z^-D
  int d = static_cast<int>(coef.size()) - 1;
  while (d > 0 && coef[d] == 0) --d;
  if (d == 0) return 0.0;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(d, d);
  for (int i = 0; i < d; ++i) companion(0, i) = -coef[i + 1];
  for (int i = 1; i < d; ++i) companion(i, i - 1) = 1.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues().cwiseAbs().maxCoeff();
}

double closedLoopRadius(const HammersteinModel& m, double gain) {
  const std::vector<double> a = m.a();
  std::vector<double> coef(std::max(m.p(), m.q() + 1) + 1, 0.0);
  coef[0] = 1.0;
  for (int i = 1; i <= m.p(); ++i) coef[i] -= a[i - 1];
  for (int j = 1; j <= m.q(); ++j) coef[j + 1] += gain * m.b[j - 1];
  return polynomialRadius(coef);
}

}  // namespace

StabilityReport checkStability(const HammersteinModel& model, double maxAmplitude) {
  StabilityReport r;
  std::vector<double> alphaPoly(model.p(), 0.0);
  alphaPoly[0] = 1.0;
  for (int i = 1; i < model.p(); ++i) alphaPoly[i] = -model.alpha[i - 1];
  r.alphaRadius = polynomialRadius(alphaPoly);
  r.smallSignalRadius = closedLoopRadius(model, model.n.derivative(0.0));
  r.closedLoopRadius = r.smallSignalRadius;
  for (int i = 1; i <= 8; ++i) {
    const double e = 2.0 * maxAmplitude * i / 8.0;
    if (e <= 0) break;
    r.closedLoopRadius = std::max(r.closedLoopRadius, closedLoopRadius(model, model.n(e) / e));
  }
  r.stable = std::isfinite(r.closedLoopRadius) && r.alphaRadius < 1.0 && r.closedLoopRadius < 1.0;
  return r;
}

int settlingSamples(const HammersteinModel& model, double amplitude, double fraction,
                    int maxSamples) {
  std::vector<double> y(maxSamples + 1, 0.0), v(maxSamples + 1, 0.0);
  auto Y = [&](int i) { return i < 0 ? 0.0 : y[i]; };
  auto V = [&](int i) { return i < 0 ? 0.0 : v[i]; };
  for (int k = 0; k <= maxSamples; ++k) {
    if (k > 0) {
      double yk = y[k - 1];
      for (int i = 1; i < model.p(); ++i) yk += model.alpha[i - 1] * (Y(k - i) - Y(k - i - 1));
      for (int j = 1; j <= model.q(); ++j) yk += model.b[j - 1] * V(k - j);
      y[k] = yk;
    }
    v[k] = model.n(amplitude - Y(k - 1));
  }
  int settle = maxSamples;
  while (settle > 0 && std::abs(y[settle - 1] - amplitude) <= fraction * std::abs(amplitude))
    --settle;
  return settle;
}

}  // namespace mimic::avatar
