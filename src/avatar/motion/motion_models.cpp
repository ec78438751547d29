#include "avatar/motion/motion_models.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace mimic::avatar {

namespace {
constexpr int kH = kMaxModelOrder;  // history width
constexpr int kB = kMaxBasis;
constexpr int kAr = 8;  // max AR order stored per cluster
}  // namespace

core::Result<MotionModels> MotionModels::create(const DynamicsParams& params, uint64_t seed,
                                                const MotionOptions& options) {
  if (params.axes.empty()) return core::fail("motion models: no axes");
  if (params.clusters.empty()) return core::fail("motion models: no noise clusters");
  if (!(params.rateHz > 0)) return core::fail("motion models: rate must be > 0");
  MotionModels m;
  m.rateHz_ = params.rateHz;
  m.periodNs_ = std::llround(1e9 / params.rateHz);
  m.options_ = options;
  m.noiseOn_ = options.noise;
  m.rng_.reseed(seed);
  m.axes_ = params.markerAxes();
  m.neutral_ = params.neutral;
  const size_t n = params.axes.size();
  // Axes in the same order as markerAxes() (sorted by marker, stable).
  std::vector<const AxisDynamics*> sorted;
  for (const AxisDynamics& a : params.axes) sorted.push_back(&a);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](auto* x, auto* y) { return x->marker < y->marker; });
  m.marker_.resize(n);
  m.cluster_.resize(n);
  m.p_.resize(n);
  m.q_.resize(n);
  m.nBasis_.resize(n);
  m.alpha_.assign(n * kH, 0.0);
  m.b_.assign(n * kH, 0.0);
  m.c_.assign(n * kB, 0.0);
  m.invScale_.assign(n * kB, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const AxisDynamics& a = *sorted[i];
    const HammersteinModel& h = a.model;
    if (h.p() > kH || h.q() > kH || h.q() < 1 || h.n.coeffs.size() > kB ||
        h.n.coeffs.size() != h.n.scales.size() + 1)
      return core::fail("motion models: axis " + std::to_string(i) + " has unsupported orders");
    if (a.cluster < 0 || a.cluster >= static_cast<int>(params.clusters.size()))
      return core::fail("motion models: axis " + std::to_string(i) + " has no noise cluster");
    if (!checkStability(h, 1.0).stable)
      return core::fail("motion models: axis " + std::to_string(i) + " is unstable");
    m.marker_[i] = a.marker;
    m.cluster_[i] = a.cluster;
    m.p_[i] = h.p();
    m.q_[i] = h.q();
    m.nBasis_[i] = static_cast<int>(h.n.coeffs.size());
    for (int k = 0; k + 1 < h.p(); ++k) m.alpha_[i * kH + k] = h.alpha[k];
    for (int k = 0; k < h.q(); ++k) m.b_[i * kH + k] = h.b[k];
    for (size_t k = 0; k < h.n.coeffs.size(); ++k) m.c_[i * kB + k] = h.n.coeffs[k];
    for (size_t k = 0; k < h.n.scales.size(); ++k)
      m.invScale_[i * kB + k + 1] = 1.0 / h.n.scales[k];
  }
  const size_t nc = params.clusters.size();
  m.phi_.assign(nc * kAr, 0.0);
  m.sigmaW_.assign(nc, 0.0);
  m.noiseHist_.assign(nc * kAr, 0.0);
  m.noiseNow_.assign(nc, 0.0);
  for (size_t c = 0; c < nc; ++c) {
    const ArProcess& ar = params.clusters[c].ar;
    if (ar.phi.size() > kAr || !ar.isStationary())
      return core::fail("motion models: cluster " + std::to_string(c) + " AR process is invalid");
    for (size_t k = 0; k < ar.phi.size(); ++k) m.phi_[c * kAr + k] = ar.phi[k];
    m.sigmaW_[c] = ar.sigmaW * options.noiseGain;
  }
  m.yHist_.assign(n * kH, 0.0);
  m.vHist_.assign(n * kH, 0.0);
  m.command_.assign(n, 0.0);
  m.lastTarget_.assign(n, 0.0);
  m.prev_.assign(n, 0.0);
  m.cur_.assign(n, 0.0);
  m.display_.assign(n, 0.0);
  m.relaxFactor_ = options.lostRelaxSeconds > 0
                       ? std::exp(-1.0 / (params.rateHz * options.lostRelaxSeconds))
                       : 0.0;
  return m;
}

void MotionModels::reset(std::span<const double> displacement) {
  assert(displacement.empty() || displacement.size() == marker_.size());
  const size_t n = marker_.size();
  for (size_t i = 0; i < n; ++i) {
    const double y = displacement.empty() ? 0.0 : displacement[i];
    for (int k = 0; k < kH; ++k) {
      yHist_[i * kH + k] = y;
      vHist_[i * kH + k] = 0.0;
    }
    command_[i] = lastTarget_[i] = prev_[i] = cur_[i] = display_[i] = y;
  }
  std::fill(noiseHist_.begin(), noiseHist_.end(), 0.0);
  std::fill(noiseNow_.begin(), noiseNow_.end(), 0.0);
  accNs_ = 0;
  lost_ = false;
  lostSeconds_ = 0;
}

void MotionModels::tick() {
  const size_t nc = sigmaW_.size();
  if (noiseOn_) {
    for (size_t c = 0; c < nc; ++c) {
      double* h = &noiseHist_[c * kAr];
      const double* phi = &phi_[c * kAr];
      double v = sigmaW_[c] * rng_.normal();
      for (int k = 0; k < kAr; ++k) v += phi[k] * h[k];
      for (int k = kAr - 1; k > 0; --k) h[k] = h[k - 1];
      h[0] = v;
      noiseNow_[c] = v;
    }
  }
  if (lost_) {
    lostSeconds_ += 1.0 / rateHz_;
    if (lostSeconds_ > options_.lostHoldSeconds)
      for (double& u : command_) u *= relaxFactor_;
  }
  const size_t n = marker_.size();
  for (size_t i = 0; i < n; ++i) {
    double* yh = &yHist_[i * kH];
    double* vh = &vHist_[i * kH];
    const double* al = &alpha_[i * kH];
    const double* bb = &b_[i * kH];
    // y[k] = y[k-1] + sum alpha_i (y[k-i] - y[k-i-1]) + sum b_j v[k-j]
    double y = yh[0];
    for (int k = 0; k + 1 < p_[i]; ++k) y += al[k] * (yh[k] - yh[k + 1]);
    for (int k = 0; k < q_[i]; ++k) y += bb[k] * vh[k];
    // v[k] = N((u[k] - y[k-1]) (1 + n[k]))
    const double e = (command_[i] - yh[0]) * (noiseOn_ ? 1.0 + noiseNow_[cluster_[i]] : 1.0);
    const double* c = &c_[i * kB];
    const double* is = &invScale_[i * kB];
    const double ae = std::abs(e);
    double v = c[0] * e;
    for (int k = 1; k < nBasis_[i]; ++k) v += c[k] * e / (1.0 + ae * is[k]);
    for (int k = kH - 1; k > 0; --k) {
      yh[k] = yh[k - 1];
      vh[k] = vh[k - 1];
    }
    yh[0] = y;
    vh[0] = v;
    prev_[i] = cur_[i];
    cur_[i] = y;
  }
  ++ticks_;
}

void MotionModels::step(std::span<const double> targets, double dtSeconds) {
  assert(targets.empty() || targets.size() == marker_.size());
  assert(dtSeconds >= 0);
  if (targets.empty()) {
    if (!lost_) {
      lost_ = true;
      lostSeconds_ = 0;
    }
  } else {
    lost_ = false;
    std::copy(targets.begin(), targets.end(), command_.begin());
    std::copy(targets.begin(), targets.end(), lastTarget_.begin());
  }
  accNs_ += std::llround(dtSeconds * 1e9);
  int done = 0;
  while (accNs_ >= periodNs_ && done < options_.maxTicksPerStep) {
    tick();
    accNs_ -= periodNs_;
    ++done;
  }
  if (accNs_ >= periodNs_) accNs_ = periodNs_ - 1;  // drop the time we could not run
  const double frac = static_cast<double>(accNs_) / static_cast<double>(periodNs_);
  for (size_t i = 0; i < marker_.size(); ++i) display_[i] = prev_[i] + frac * (cur_[i] - prev_[i]);
}

void MotionModels::markerPositions(std::span<Eigen::Vector2d> out) const {
  assert(out.size() == static_cast<size_t>(kMarkers));
  for (int m = 0; m < kMarkers; ++m) out[m] = neutral_[m];
  for (size_t i = 0; i < marker_.size(); ++i)
    out[marker_[i]] += display_[i] * axes_.axes[i].direction;
}

void MotionModels::targetsFromShape(const Shape68& shape, std::span<double> out) const {
  assert(out.size() == marker_.size());
  for (size_t i = 0; i < marker_.size(); ++i)
    out[i] = axes_.axes[i].direction.dot(shape[marker_[i]] - neutral_[marker_[i]]);
}

}  // namespace mimic::avatar
