#include "analysis/fitting/one_euro_filter.h"

#include <cmath>

namespace mimic::analysis {
namespace {

constexpr double kTwoPi = 6.283185307179586;

float alpha(double cutoffHz, double dt) {
  const double tau = 1.0 / (kTwoPi * cutoffHz);
  return static_cast<float>(1.0 / (1.0 + tau / dt));
}

}  // namespace

OneEuroFilter::OneEuroFilter(int channels, OneEuroParams params)
    : params_(params), x_(channels, 0.f), dx_(channels, 0.f) {}

void OneEuroFilter::apply(float* v, double dt) {
  const int n = static_cast<int>(x_.size());
  if (!primed_ || dt <= 0) {
    for (int i = 0; i < n; ++i) {
      if (!primed_) dx_[i] = 0;
      x_[i] = v[i];
    }
    primed_ = true;
    return;
  }
  const float ad = alpha(params_.derivativeCutoffHz, dt);
  for (int i = 0; i < n; ++i) {
    const float d = static_cast<float>((v[i] - x_[i]) / dt);
    dx_[i] += ad * (d - dx_[i]);
    const double cutoff = params_.minCutoffHz + params_.beta * std::abs(dx_[i]);
    x_[i] += alpha(cutoff, dt) * (v[i] - x_[i]);
    v[i] = x_[i];
  }
}

}  // namespace mimic::analysis
