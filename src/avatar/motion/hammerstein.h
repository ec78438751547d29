// Closed-loop Hammerstein model of one marker axis (thesis 5.2.2.1, eq. 5.2-5.4, 5.6).
//
//   e[k] = (u[k] - y[k-1]) (1 + n[k])          command (n = command noise, 0 when off)
//   v[k] = N(e[k])                             static nonlinearity
//   y[k] = sum_i a_i y[k-i] + sum_j b_j v[k-j] linear ARX part, i = 1..p, j = 1..q
//
// u is the target displacement, y the marker displacement, all in iod units at the internal
// rate (kInternalRateHz). Choices made here, with reasons:
//  - A(q) = 1 - sum a_i q^-i is constrained to contain the integrator (1 - q^-1), i.e.
//    sum a_i = 1. Then the only rest point is y = u ("the system evolves with its own dynamics
//    until it reaches that control value") and the model is invariant to where the neutral is.
//    It is stored as the increment form: dy[k] = sum_i alpha_i dy[k-i] + sum_j b_j v[k-j]
//    (i = 1..p-1); a() returns the thesis coefficients.
//  - N(e) = c_0 e + sum_m c_m e / (1 + |e| / s_m), c_m >= 0, sum c_m = 1: odd, monotone,
//    unit slope at 0 (the gain lives in b), saturating unless c_0 > 0. Saturation is what makes
//    large steps take longer: the settling time depends on the amplitude.
// Stability (checkStability, also run when a dynamics file is loaded): closed-loop poles of the
// loop linearised at the secant gains N(e)/e over the trained amplitude range, and the poles of
// the alpha part, must lie inside the unit circle (a frozen-gain check, not a proof for the
// nonlinear loop). Identification lives in avatar/learning/hammerstein_identification.h.
// Models are plain values: const use is thread-safe.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace mimic::avatar {

constexpr int kMaxModelOrder = 4;  // p, q <= 4
constexpr int kMaxBasis = 4;       // number of N basis functions (c_0..c_3)

struct StaticNonlinearity {
  std::vector<double> scales;       // s_1..s_{M-1} (iod)
  std::vector<double> coeffs{1.0};  // c_0..c_{M-1}, c >= 0, sum = 1

  double operator()(double e) const;
  double derivative(double e) const;
  double inverse(double v) const;  // v beyond the supremum maps to a large finite e
  double supremum() const;         // lim_{e->inf} N(e); +inf when c_0 > 0
  bool isLinear() const;
  // g_0(e) = e, g_m(e) = e / (1 + |e| / scales[m-1]).
  static double basis(int m, double e, std::span<const double> scales);
  static StaticNonlinearity linear() { return {}; }
};

struct HammersteinModel {
  std::vector<double> alpha;   // p-1 increment coefficients
  std::vector<double> b{0.3};  // q input coefficients b_1..b_q
  StaticNonlinearity n;

  int p() const { return static_cast<int>(alpha.size()) + 1; }
  int q() const { return static_cast<int>(b.size()); }
  std::vector<double> a() const;  // thesis a_1..a_p, sum = 1
};

// The model that behaves on trajectories multiplied by s (> 0) as model does on the originals:
// s N(e / s) = c_0 e + sum c_m e / (1 + |e| / (s s_m)), so only the N scales change. Lets one
// model identified on amplitude-normalised trajectories serve axes of different amplitude scale.
HammersteinModel rescaledModel(HammersteinModel model, double s);

// Simulates the closed loop: out[k] = y[k] for k < history, the model beyond. Samples before 0
// repeat sample 0. noise (optional, same length as u) is n[k] of eq. 5.6.
void simulateClosedLoop(const HammersteinModel& model, std::span<const double> u,
                        std::span<const double> y, int history, std::span<double> out,
                        std::span<const double> noise = {});

struct StabilityReport {
  double alphaRadius = 0;        // spectral radius of 1 - sum alpha_i z^-i (0 when p = 1)
  double closedLoopRadius = 0;   // largest over the secant gains checked
  double smallSignalRadius = 0;  // at gain N'(0) = 1
  bool stable = false;
};

// Checks the loop linearised at secant gains N(e)/e for |e| in [0, 2 * maxAmplitude].
StabilityReport checkStability(const HammersteinModel& model, double maxAmplitude);

// Samples for a step 0 -> amplitude from rest to enter and stay within fraction of it.
int settlingSamples(const HammersteinModel& model, double amplitude, double fraction = 0.1,
                    int maxSamples = 250);

}  // namespace mimic::avatar
