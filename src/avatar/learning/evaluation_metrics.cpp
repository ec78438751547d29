#include "avatar/learning/evaluation_metrics.h"

#include <algorithm>
#include <cmath>

#include "avatar/learning/transitions.h"  // smoothSignal

namespace mimic::avatar {

double transitionError(const StepRecord& r, std::span<const double> pred,
                       std::span<const double> reference) {
  double sum = 0;
  int n = 0;
  for (size_t k = r.history; k < reference.size(); ++k, ++n) {
    const double d = (pred[k] - reference[k]) / r.amplitude;
    sum += std::isfinite(d) ? d * d : 1e6;
  }
  return n ? std::sqrt(sum / n) : 0.0;
}

std::vector<double> interpolatedPrediction(const StepRecord& r, double start, double target,
                                           int duration, bool smooth) {
  std::vector<double> out(r.y.size());
  for (size_t k = 0; k < out.size(); ++k) {
    if (static_cast<int>(k) < r.history) {
      out[k] = r.y[k];
      continue;
    }
    double t = std::clamp((static_cast<double>(k) - r.switchIndex) / duration, 0.0, 1.0);
    if (smooth) t = t * t * (3 - 2 * t);
    out[k] = start + (target - start) * t;
  }
  return out;
}

OracleSmoothstep oracleSmoothstep(const StepRecord& r, double start, double target,
                                  std::span<const double> smoothed) {
  OracleSmoothstep best{0, INFINITY, INFINITY};
  for (int d = 1; d <= 60; ++d) {
    const std::vector<double> p = interpolatedPrediction(r, start, target, d, true);
    const double e = transitionError(r, p, r.y);
    if (e < best.error) best = {d, e, transitionError(r, p, smoothed)};
  }
  return best;
}

double jitterFloorError(const StepRecord& r) {
  return transitionError(r, smoothSignal(r.y), r.y);
}

std::pair<LandmarkTrack, LandmarkTrack> splitTrack(const LandmarkTrack& t, double testFraction) {
  const size_t cut = static_cast<size_t>(std::llround(t.size() * (1.0 - testFraction)));
  LandmarkTrack a, b;
  a.name = t.name + ":train";
  b.name = t.name + ":test";
  a.timestampsUs.assign(t.timestampsUs.begin(), t.timestampsUs.begin() + cut);
  a.ok.assign(t.ok.begin(), t.ok.begin() + cut);
  a.landmarksPx.assign(t.landmarksPx.begin(), t.landmarksPx.begin() + cut);
  b.timestampsUs.assign(t.timestampsUs.begin() + cut, t.timestampsUs.end());
  b.ok.assign(t.ok.begin() + cut, t.ok.end());
  b.landmarksPx.assign(t.landmarksPx.begin() + cut, t.landmarksPx.end());
  return {std::move(a), std::move(b)};
}

}  // namespace mimic::avatar
