// Runtime motion models: all marker axes of a face, advanced at display rate (thesis 5.2-5.3).
//
// What it represents: the avatar's facial motion state. Each axis is a closed-loop Hammerstein
// system (hammerstein.h) driven by its target displacement; command noise (eq. 5.6) comes from
// one AR(3) stream per noise cluster, so markers of a cluster stay synchronised and clusters
// vary independently (5.2.3).
//
// Timing: the models tick at their fixed internal rate (params.rateHz, 25 Hz) whatever the
// display rate; step(dt) accumulates display time (integer nanoseconds, no drift) and runs
// 0..maxTicksPerStep ticks, dropping time beyond that (a stalled display does not make the face
// race). displacements() interpolates between the last two ticks, so the display is smooth at
// any rate at the cost of up to one internal period (40 ms) of latency.
// Targets: one displacement per axis (iod); they may change at any step, also in the middle of
// a transition (the loop then steers towards the new target, the velocity stays continuous).
// An empty span means the target is lost: the last target is held for lostHoldSeconds, then the
// command decays exponentially to the neutral (0) with time constant lostRelaxSeconds, so the
// face relaxes instead of freezing, through the same dynamics.
// Determinism: the same params, seed and sequence of step() calls give bit-identical output.
// Cost: no allocation after create(); one tick of 68 markers is a few hundred flops.
// Thread safety: none; one owner (the render thread) calls step() and reads the output.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "avatar/motion/dynamics_params.h"
#include "avatar/motion/motion_rng.h"

namespace mimic::avatar {

struct MotionOptions {
  bool noise = true;
  double noiseGain = 1.0;  // scales every cluster's noise
  double lostHoldSeconds = 0.3;
  double lostRelaxSeconds = 0.8;
  int maxTicksPerStep = 8;
};

class MotionModels {
 public:
  // Fails when the parameters are inconsistent (orders, cluster indices, unstable models).
  static core::Result<MotionModels> create(const DynamicsParams& params, uint64_t seed,
                                           const MotionOptions& options = {});

  int axisCount() const { return static_cast<int>(marker_.size()); }
  double rateHz() const { return rateHz_; }
  const MarkerAxes& axes() const { return axes_; }
  int64_t ticks() const { return ticks_; }

  // Advances by dtSeconds (>= 0) of display time. targets: axisCount() displacements, or empty
  // when the target is lost. Requires targets.size() in {0, axisCount()}.
  void step(std::span<const double> targets, double dtSeconds);

  // Displacement per axis at the current display time (iod).
  std::span<const double> displacements() const { return display_; }

  // Marker positions in the canonical face frame: neutral + sum of axis displacements.
  // Requires out.size() == kMarkers.
  void markerPositions(std::span<Eigen::Vector2d> out) const;

  // Projects a canonical-frame shape (e.g. an analysed expression) onto the axes: the targets
  // for step(). Requires out.size() == axisCount().
  void targetsFromShape(const Shape68& canonicalShape, std::span<double> out) const;

  // Puts every axis at rest at the given displacements (empty = neutral); noise state cleared.
  void reset(std::span<const double> displacement = {});
  void setNoiseEnabled(bool on) { noiseOn_ = on; }
  void reseed(uint64_t seed) { rng_.reseed(seed); }

 private:
  MotionModels() = default;
  void tick();

  double rateHz_ = kInternalRateHz;
  int64_t periodNs_ = 40'000'000;
  int64_t accNs_ = 0;
  int64_t ticks_ = 0;
  MotionOptions options_;
  bool noiseOn_ = true;
  MotionRng rng_;
  MarkerAxes axes_;
  Shape68 neutral_{};

  // Per axis, structure of arrays; histories are kMaxModelOrder wide (index 0 = most recent).
  std::vector<int> marker_, cluster_, p_, q_, nBasis_;
  std::vector<double> alpha_, b_, c_, invScale_;  // kMaxModelOrder / kMaxBasis wide
  std::vector<double> yHist_, vHist_;             // y[k-1..], v[k-1..]
  std::vector<double> command_, lastTarget_;
  std::vector<double> prev_, cur_, display_;
  double lostSeconds_ = 0;
  bool lost_ = false;
  double relaxFactor_ = 1.0;  // per-tick decay of the command while lost

  // Per cluster AR state.
  std::vector<double> phi_, sigmaW_, noiseHist_, noiseNow_;  // phi/noiseHist kMaxArOrder wide
};

}  // namespace mimic::avatar
