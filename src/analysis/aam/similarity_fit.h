// The least-squares 2D similarity fit, written once for everything that fits one: the closed
// form of Umeyama's solution without reflection (for 2D points the optimal scaled rotation is
// [[a, -b], [b, a]] with a = sum(f . t) / sum |f|^2 and b = sum(f x t) / sum |f|^2 on centred
// points). Users: analysis::alignSimilarity (shape_alignment.h, interleaved float shapes) and
// avatar::fitSimilarity (avatar/motion/motion_signals.h, 68 double markers, on a subset).
// Everything is accumulated in double whatever the points' type, so both keep their precision.
// Header-only (a template over how the points are read); no state, thread-safe.
#pragma once

#include <Eigen/Core>

namespace mimic::analysis {

// x -> [[a, -b], [b, a]] (x - meanFrom) + meanTo, the least-squares map of the `from` points
// onto the `to` points.
struct SimilarityFit {
  Eigen::Vector2d meanFrom = Eigen::Vector2d::Zero();
  Eigen::Vector2d meanTo = Eigen::Vector2d::Zero();
  double a = 1, b = 0;  // valid only when spread > 0; else the identity's
  double spread = 0;    // sum |from_i - meanFrom|^2: 0 when the from points all coincide
};

// from(i) and to(i), i in [0, n), n >= 1, return the i-th point pair as Eigen::Vector2d.
template <class From, class To>
SimilarityFit fitSimilarityLeastSquares(Eigen::Index n, From from, To to) {
  SimilarityFit s;
  for (Eigen::Index i = 0; i < n; ++i) {
    s.meanFrom += from(i);
    s.meanTo += to(i);
  }
  s.meanFrom /= static_cast<double>(n);
  s.meanTo /= static_cast<double>(n);
  double sab = 0, sba = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d f = from(i) - s.meanFrom, t = to(i) - s.meanTo;
    sab += f.x() * t.x() + f.y() * t.y();
    sba += f.x() * t.y() - f.y() * t.x();
    s.spread += f.x() * f.x() + f.y() * f.y();
  }
  if (s.spread > 0) {
    s.a = sab / s.spread;
    s.b = sba / s.spread;
  }
  return s;
}

}  // namespace mimic::analysis
