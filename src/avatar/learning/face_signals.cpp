#include "avatar/learning/face_signals.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mimic::avatar {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Shape68 transformed(const Shape68& s, const Similarity& t) {
  Shape68 out;
  for (int i = 0; i < kMarkers; ++i) out[i] = t.apply(s[i]);
  return out;
}

double median(std::vector<double>& v) {
  if (v.empty()) return kNaN;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  return m;
}

Shape68 medianShape(const std::vector<Shape68>& shapes) {
  Shape68 out;
  std::vector<double> xs(shapes.size()), ys(shapes.size());
  for (int i = 0; i < kMarkers; ++i) {
    for (size_t k = 0; k < shapes.size(); ++k) {
      xs[k] = shapes[k][i].x();
      ys[k] = shapes[k][i].y();
    }
    out[i] = {median(xs), median(ys)};
  }
  return out;
}

}  // namespace

core::Result<FaceSignals> alignAndResample(const LandmarkTrack& track, double rateHz,
                                           int64_t maxGapUs) {
  if (track.okCount() < 10)
    return core::fail(track.name + ": only " + std::to_string(track.okCount()) +
                      " tracked frames (need at least 10)");
  std::vector<size_t> okIdx;
  for (size_t i = 0; i < track.size(); ++i)
    if (track.ok[i]) okIdx.push_back(i);

  // Generalised Procrustes on the rigid markers, then re-anchor on the median (neutral).
  Shape68 ref = transformed(track.landmarksPx[okIdx.front()],
                            canonicalFrame(track.landmarksPx[okIdx.front()]));
  std::vector<Shape68> aligned(okIdx.size());
  for (int iter = 0; iter < 4; ++iter) {
    for (size_t k = 0; k < okIdx.size(); ++k) {
      const Shape68& s = track.landmarksPx[okIdx[k]];
      aligned[k] = transformed(s, fitSimilarity(s, ref, rigidMarkerIndices()));
    }
    ref = medianShape(aligned);
    ref = transformed(ref, canonicalFrame(ref));
  }

  FaceSignals out;
  out.name = track.name;
  out.rateHz = rateHz;
  out.firstTimestampUs = track.timestampsUs.front();
  out.neutral = ref;
  // Full-frame aligned shapes, indexed like the track (unused where lost).
  std::vector<Shape68> full(track.size());
  for (size_t k = 0; k < okIdx.size(); ++k) full[okIdx[k]] = aligned[k];

  const double periodUs = 1e6 / rateHz;
  const int64_t t0 = track.timestampsUs.front(), t1 = track.timestampsUs.back();
  const size_t n = static_cast<size_t>(std::floor((t1 - t0) / periodUs)) + 1;
  out.shapes.resize(n);
  out.valid.assign(n, 0);
  size_t i = 0;
  for (size_t k = 0; k < n; ++k) {
    const double t = t0 + k * periodUs;
    while (i + 1 < track.size() && track.timestampsUs[i + 1] <= t) ++i;
    if (std::abs(track.timestampsUs[i] - t) < 1.0 || i + 1 >= track.size()) {
      if (track.ok[i] && std::abs(track.timestampsUs[i] - t) < 1.0) {
        out.shapes[k] = full[i];
        out.valid[k] = 1;
      }
      continue;
    }
    const int64_t ta = track.timestampsUs[i], tb = track.timestampsUs[i + 1];
    if (!track.ok[i] || !track.ok[i + 1] || tb - ta > maxGapUs) continue;
    const double w = (t - ta) / static_cast<double>(tb - ta);
    for (int m = 0; m < kMarkers; ++m) out.shapes[k][m] = (1 - w) * full[i][m] + w * full[i + 1][m];
    out.valid[k] = 1;
  }
  return out;
}

double jitterStd(std::span<const double> s) {
  std::vector<double> d;
  d.reserve(s.size());
  for (size_t k = 1; k + 1 < s.size(); ++k) {
    const double v = s[k] - 0.5 * (s[k - 1] + s[k + 1]);
    if (std::isfinite(v)) d.push_back(std::abs(v));
  }
  if (d.empty()) return 0.0;
  return 1.4826 * median(d) / std::sqrt(1.5);
}

MarkerAxes fitMarkerAxes(std::span<const FaceSignals> recordings, const AxisOptions& options,
                         std::array<MarkerAxisStats, kMarkers>* stats) {
  std::vector<MarkerAxis> list;
  std::vector<double> series;
  for (int m = 0; m < kMarkers; ++m) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
    double count = 0, jitterVar = 0, jitterW = 0;
    for (const FaceSignals& rec : recordings) {
      for (int c = 0; c < 2; ++c) {
        series.assign(rec.size(), kNaN);
        for (size_t k = 0; k < rec.size(); ++k)
          if (rec.valid[k]) series[k] = rec.shapes[k][m][c] - rec.neutral[m][c];
        const double j = jitterStd(series);
        jitterVar += j * j * rec.size();
        jitterW += rec.size();
      }
      for (size_t k = 0; k < rec.size(); ++k) {
        if (!rec.valid[k]) continue;
        const Eigen::Vector2d d = rec.shapes[k][m] - rec.neutral[m];
        mean += d;
        second += d * d.transpose();
        ++count;
      }
    }
    MarkerAxisStats st;
    Eigen::Vector2d e1 = Eigen::Vector2d::UnitY(), e2 = Eigen::Vector2d::UnitX();
    if (count > 2) {
      mean /= count;
      const Eigen::Matrix2d cov = second / count - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
      st.variance[0] = eig.eigenvalues()(1);
      st.variance[1] = eig.eigenvalues()(0);
      e1 = eig.eigenvectors().col(1);
      e2 = eig.eigenvectors().col(0);
      st.jitterVariance = jitterW > 0 ? jitterVar / jitterW : 0;
      const double v1 = std::max(0.0, st.variance[0] - st.jitterVariance);
      const double v2 = std::max(0.0, st.variance[1] - st.jitterVariance);
      st.twoAxes = v2 > 0 && v2 >= options.secondAxisMinFraction * (v1 + v2) &&
                   std::sqrt(v2) >= options.secondAxisMinStdIod;
    }
    // Deterministic sign: point down the face (image y), or right when horizontal.
    auto orient = [](Eigen::Vector2d v) {
      if (v.y() < -1e-9 || (std::abs(v.y()) <= 1e-9 && v.x() < 0)) v = -v;
      return v.normalized();
    };
    list.push_back({m, orient(e1)});
    if (st.twoAxes) list.push_back({m, orient(e2)});
    if (stats) (*stats)[m] = st;
  }
  return MarkerAxes::fromList(std::move(list));
}

Eigen::MatrixXd projectOnAxes(const FaceSignals& signals, const MarkerAxes& axes) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(signals.size()), axes.size());
  for (size_t k = 0; k < signals.size(); ++k) {
    for (int a = 0; a < axes.size(); ++a) {
      const MarkerAxis& ax = axes.axes[a];
      out(k, a) = signals.valid[k]
                      ? ax.direction.dot(signals.shapes[k][ax.marker] - signals.neutral[ax.marker])
                      : kNaN;
    }
  }
  return out;
}

}  // namespace mimic::avatar
