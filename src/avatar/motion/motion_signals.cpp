#include "avatar/motion/motion_signals.h"

#include <algorithm>

#include "analysis/aam/similarity_fit.h"

namespace mimic::avatar {

namespace {

constexpr int kRigid[] = {27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 39, 42, 45};

Eigen::Vector2d centroid(const Shape68& s, int begin, int end) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = begin; i < end; ++i) c += s[i];
  return c / (end - begin);
}

}  // namespace

std::span<const int> rigidMarkerIndices() { return kRigid; }

Similarity fitSimilarity(const Shape68& from, const Shape68& to, std::span<const int> indices) {
  const analysis::SimilarityFit fit = analysis::fitSimilarityLeastSquares(
      static_cast<Eigen::Index>(indices.size()), [&](Eigen::Index k) { return from[indices[k]]; },
      [&](Eigen::Index k) { return to[indices[k]]; });
  Similarity s;
  if (fit.spread <= 0) return s;
  s.sR << fit.a, -fit.b, fit.b, fit.a;
  s.t = fit.meanTo - s.sR * fit.meanFrom;
  return s;
}

Similarity canonicalFrame(const Shape68& shape) {
  // Eye centres from all six points of each eye: blinks move lids symmetrically.
  const Eigen::Vector2d l = centroid(shape, 36, 42), r = centroid(shape, 42, 48);
  const Eigen::Vector2d d = r - l;
  const double len2 = d.squaredNorm();
  Similarity s;
  if (len2 <= 0) return s;
  // Map d to (1, 0): rotate by -angle(d) and scale by 1/|d|.
  const double a = d.x() / len2, b = -d.y() / len2;
  s.sR << a, -b, b, a;
  s.t = -s.sR * (0.5 * (l + r));
  return s;
}

MarkerAxes MarkerAxes::fromList(std::vector<MarkerAxis> list) {
  std::stable_sort(list.begin(), list.end(),
                   [](const MarkerAxis& a, const MarkerAxis& b) { return a.marker < b.marker; });
  MarkerAxes out;
  out.axes = std::move(list);
  out.first.fill(-1);
  out.count.fill(0);
  for (int a = 0; a < out.size(); ++a) {
    const int m = out.axes[a].marker;
    if (out.first[m] < 0) out.first[m] = a;
    ++out.count[m];
  }
  return out;
}

}  // namespace mimic::avatar
