#include "avatar/motion/ar_process.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace mimic::avatar {

bool ArProcess::isStationary() const {
  const int p = static_cast<int>(phi.size());
  if (p == 0) return true;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(p, p);
  for (int i = 0; i < p; ++i) companion(0, i) = phi[i];
  for (int i = 1; i < p; ++i) companion(i, i - 1) = 1.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues().cwiseAbs().maxCoeff() <
         1.0;
}

double ArProcess::stationaryStd() const {
  if (!isStationary()) return std::numeric_limits<double>::infinity();
  const int p = static_cast<int>(phi.size());
  // Impulse response energy: var(n) = sigmaW^2 sum psi_k^2.
  std::vector<double> hist(p, 0.0);  // hist[i] = psi_{k-1-i}
  double energy = 1.0, last = 1.0;
  if (p > 0) hist[0] = 1.0;
  for (int k = 1; k < 100000; ++k) {
    double v = 0;
    for (int i = 0; i < p; ++i) v += phi[i] * hist[i];
    for (int i = p - 1; i > 0; --i) hist[i] = hist[i - 1];
    if (p > 0) hist[0] = v;
    energy += v * v;
    last = v;
    if (k > 50 && std::abs(last) < 1e-12) break;
  }
  return sigmaW * std::sqrt(energy);
}

std::vector<double> generateAr(const ArProcess& process, size_t n, MotionRng& rng, int burnIn) {
  const int p = static_cast<int>(process.phi.size());
  std::vector<double> hist(p, 0.0), out;
  out.reserve(n);
  for (long k = -burnIn; k < static_cast<long>(n); ++k) {
    double v = process.sigmaW * rng.normal();
    for (int i = 0; i < p; ++i) v += process.phi[i] * hist[i];
    for (int i = p - 1; i > 0; --i) hist[i] = hist[i - 1];
    if (p > 0) hist[0] = v;
    if (k >= 0) out.push_back(v);
  }
  return out;
}

}  // namespace mimic::avatar
