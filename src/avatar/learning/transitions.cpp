#include "avatar/learning/transitions.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "avatar/learning/face_signals.h"

namespace mimic::avatar {

double medianOf(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TransitionCounts& TransitionCounts::operator+=(const TransitionCounts& o) {
  moves += o.moves;
  accepted += o.accepted;
  rejectedPlateau += o.rejectedPlateau;
  rejectedAmplitude += o.rejectedAmplitude;
  rejectedEdge += o.rejectedEdge;
  rejectedLong += o.rejectedLong;
  return *this;
}

namespace {

constexpr int kHalf = 3;  // Gaussian kernel radius, sigma = 1 sample

std::array<double, 2 * kHalf + 1> gaussianKernel() {
  std::array<double, 2 * kHalf + 1> h{};
  double sum = 0;
  for (int i = -kHalf; i <= kHalf; ++i) sum += h[i + kHalf] = std::exp(-0.5 * i * i);
  for (double& v : h) v /= sum;
  return h;
}

// Std of the central-difference velocity of the smoothed signal, per unit white-noise std.
double velocityNoiseGain() {
  const auto h = gaussianKernel();
  double var = 0;
  for (int i = -kHalf - 1; i <= kHalf + 1; ++i) {
    auto at = [&](int j) { return (j < -kHalf || j > kHalf) ? 0.0 : h[j + kHalf]; };
    const double c = 0.5 * (at(i + 1) - at(i - 1));
    var += c * c;
  }
  return std::sqrt(var);
}

}  // namespace

std::vector<double> smoothSignal(std::span<const double> x) {
  static const auto h = gaussianKernel();
  const int n = static_cast<int>(x.size());
  std::vector<double> out(x.size());
  for (int k = 0; k < n; ++k) {
    double s = 0, w = 0;
    for (int i = -kHalf; i <= kHalf; ++i) {
      const int j = k + i;
      if (j < 0 || j >= n) continue;  // renormalised at the edges
      s += h[i + kHalf] * x[j];
      w += h[i + kHalf];
    }
    out[k] = s / w;
  }
  return out;
}

namespace {

void extractRun(std::span<const double> raw, int offset, double jitter, int recording, int axis,
                const TransitionOptions& o, std::vector<Transition>& out, TransitionCounts& c) {
  const int n = static_cast<int>(raw.size());
  const std::vector<double> s = smoothSignal(raw);
  std::vector<double> v(n, 0.0);
  for (int k = 1; k + 1 < n; ++k) v[k] = 0.5 * (s[k + 1] - s[k - 1]);
  static const double gain = velocityNoiseGain();
  const double vth = std::max(o.velocityJitter * gain * jitter, 1e-9);
  const int P = o.plateauSamples;
  int k = 0;
  while (k < n) {
    if (std::abs(v[k]) <= vth) {
      ++k;
      continue;
    }
    const double sign = v[k] > 0 ? 1.0 : -1.0;
    const int m0 = k;
    while (k + 1 < n && sign * v[k + 1] > 0.5 * vth) ++k;
    const int m1 = k;
    ++k;
    ++c.moves;
    if (m0 - P < 0 || m1 + P >= n) {
      ++c.rejectedEdge;
      continue;
    }
    auto stats = [&](int a, int b) {  // mean and range of s[a, b)
      double mean = 0, lo = s[a], hi = s[a];
      for (int j = a; j < b; ++j) {
        mean += s[j];
        lo = std::min(lo, s[j]);
        hi = std::max(hi, s[j]);
      }
      return std::array<double, 2>{mean / (b - a), hi - lo};
    };
    const auto pre = stats(m0 - P, m0), post = stats(m1 + 1, m1 + 1 + P);
    const double amp = post[0] - pre[0];
    if (amp * sign <= 0 || std::abs(amp) < o.minAmplitudeIod ||
        std::abs(amp) < o.minAmplitudeJitter * jitter) {
      ++c.rejectedAmplitude;
      continue;
    }
    const double tol = o.plateauTolerance * std::abs(amp);
    if (pre[1] > tol || post[1] > tol) {
      ++c.rejectedPlateau;
      continue;
    }
    // Onset: walk back from the move to the last sample still near the start value.
    auto departed = [&](int j) { return sign * (s[j] - pre[0]) > o.onsetFraction * std::abs(amp); };
    int onset = m0;
    if (departed(onset)) {
      while (onset - 1 >= m0 - P && departed(onset - 1)) --onset;
    } else {
      while (onset < m1 && !departed(onset)) ++onset;
    }
    if (m1 - onset > o.maxMoveSamples) {
      ++c.rejectedLong;
      continue;
    }
    const int sw = onset - o.switchLead;
    const int begin = sw - o.historySamples;
    if (begin < 0) {
      ++c.rejectedEdge;
      continue;
    }
    int settle = m1 + P;
    while (settle - 1 > onset &&
           std::abs(s[settle - 1] - post[0]) <= o.settleFraction * std::abs(amp))
      --settle;
    int end = m1 + P;
    while (end + 1 < n && end + 1 <= settle + o.maxTailSamples + P &&
           std::abs(s[end + 1] - post[0]) <= 0.5 * tol)
      ++end;
    Transition t;
    t.recording = recording;
    t.axis = axis;
    t.begin = offset + begin;
    t.switchIndex = sw - begin;
    t.settleIndex = settle - begin;
    t.y.assign(raw.begin() + begin, raw.begin() + end + 1);
    t.startValue = pre[0];
    t.targetValue = post[0];
    out.push_back(std::move(t));
    ++c.accepted;
  }
}

}  // namespace

std::vector<Transition> extractTransitions(std::span<const double> signal, int recording, int axis,
                                           const TransitionOptions& options,
                                           TransitionCounts* counts) {
  std::vector<Transition> out;
  TransitionCounts c;
  const double jitter = jitterStd(signal);
  const int n = static_cast<int>(signal.size());
  const int minRun = 2 * options.plateauSamples + options.historySamples + 4;
  int k = 0;
  while (k < n) {
    while (k < n && !std::isfinite(signal[k])) ++k;
    const int r0 = k;
    while (k < n && std::isfinite(signal[k])) ++k;
    if (k - r0 >= minRun)
      extractRun(signal.subspan(r0, k - r0), r0, jitter, recording, axis, options, out, c);
  }
  if (counts) *counts += c;
  return out;
}

}  // namespace mimic::avatar
