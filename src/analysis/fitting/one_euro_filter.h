// The One Euro filter (Casiez, Roussel & Vogel, CHI 2012), as MediaPipe smooths landmarks with
// it: a first-order low-pass whose cut-off rises with the signal's speed, so a still face is
// smoothed strongly and a moving one follows with little lag.
//
//   cutoff = minCutoffHz + beta * |dx/dt (low-passed at derivativeCutoffHz)|
//   alpha  = 1 / (1 + tau / dt), tau = 1 / (2 pi cutoff);  x_hat += alpha (x - x_hat)
//
// One filter holds N channels (e.g. 136 landmark coordinates); each is filtered independently
// with the same parameters. Not thread-safe; no allocation after construction.
#pragma once

#include <vector>

namespace mimic::analysis {

struct OneEuroParams {
  float minCutoffHz = 1.0f;
  float beta = 0.05f;             // per unit of the signal's speed (units / s)
  float derivativeCutoffHz = 1.0f;
};

class OneEuroFilter {
 public:
  OneEuroFilter(int channels, OneEuroParams params);
  // Filters `values` in place; dtSeconds > 0 since the previous call (the first call after
  // construction or reset() passes the values through).
  void apply(float* values, double dtSeconds);
  void reset() { primed_ = false; }
  const OneEuroParams& params() const { return params_; }

 private:
  OneEuroParams params_;
  std::vector<float> x_, dx_;
  bool primed_ = false;
};

}  // namespace mimic::analysis
