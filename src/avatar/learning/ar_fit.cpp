#include "avatar/learning/ar_fit.h"

#include <algorithm>
#include <cmath>

namespace mimic::avatar {

ArProcess fitYuleWalker(std::span<const std::vector<double>> segments, int order) {
  std::vector<double> r(order + 1, 0.0);
  double count = 0;
  for (const auto& s : segments) {
    const int n = static_cast<int>(s.size());
    count += n;
    for (int l = 0; l <= order; ++l)
      for (int k = 0; k + l < n; ++k) r[l] += s[k] * s[k + l];
  }
  ArProcess out;
  out.phi.assign(order, 0.0);
  if (count <= 0 || r[0] <= 0) return out;
  for (double& v : r) v /= count;
  // Levinson-Durbin.
  std::vector<double> a(order + 1, 0.0), prev;
  double err = r[0];
  for (int m = 1; m <= order; ++m) {
    double acc = r[m];
    for (int i = 1; i < m; ++i) acc -= a[i] * r[m - i];
    const double k = acc / err;
    prev = a;
    a[m] = k;
    for (int i = 1; i < m; ++i) a[i] = prev[i] - k * prev[m - i];
    err *= (1 - k * k);
  }
  for (int i = 0; i < order; ++i) out.phi[i] = a[i + 1];
  out.sigmaW = std::sqrt(std::max(err, 0.0));
  return out;
}

ArProcess fitBurg(std::span<const std::vector<double>> segments, int order) {
  std::vector<std::vector<double>> f, b;
  double energy = 0, count = 0;
  for (const auto& s : segments) {
    if (static_cast<int>(s.size()) <= order) continue;
    f.push_back(s);
    b.push_back(s);
    for (double v : s) energy += v * v;
    count += s.size();
  }
  ArProcess out;
  out.phi.assign(order, 0.0);
  if (count <= 0 || energy <= 0) return out;
  std::vector<double> a(order + 1, 0.0), prev;  // A(z) = 1 + sum a_i z^-i
  a[0] = 1.0;
  double err = energy / count;
  for (int m = 1; m <= order; ++m) {
    double num = 0, den = 0;
    for (size_t s = 0; s < f.size(); ++s)
      for (size_t k = m; k < f[s].size(); ++k) {
        num += f[s][k] * b[s][k - 1];
        den += f[s][k] * f[s][k] + b[s][k - 1] * b[s][k - 1];
      }
    const double K = den > 0 ? -2.0 * num / den : 0.0;
    prev = a;
    for (int i = 1; i < m; ++i) a[i] = prev[i] + K * prev[m - i];
    a[m] = K;
    for (size_t s = 0; s < f.size(); ++s)
      for (size_t k = f[s].size() - 1; k >= static_cast<size_t>(m); --k) {
        const double fk = f[s][k] + K * b[s][k - 1];
        b[s][k] = b[s][k - 1] + K * f[s][k];
        f[s][k] = fk;
      }
    err *= (1 - K * K);
  }
  for (int i = 0; i < order; ++i) out.phi[i] = -a[i + 1];
  out.sigmaW = std::sqrt(std::max(err, 0.0));
  return out;
}

}  // namespace mimic::avatar
