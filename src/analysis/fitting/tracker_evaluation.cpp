#include "analysis/fitting/tracker_evaluation.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace mimic::analysis {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2) return v[mid];
  const double upper = v[mid];
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + mid));
}

// In float, as the landmarks were measured.
double distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const cv::Point2f fa = toPoint2f(a), fb = toPoint2f(b);
  return std::hypot(fa.x - fb.x, fa.y - fb.y);
}

}  // namespace

float interOcular(const Shape68& l) { return static_cast<float>(distance(l[36], l[45])); }

TrackComparison compareTracks(const LandmarkTrack2d& a, const LandmarkTrack2d& b) {
  assert(a.size() == b.size());
  TrackComparison out;
  std::vector<double> nme;
  for (size_t t = 0; t < a.size(); ++t) {
    if (!a[t] || !b[t]) continue;
    const double iod = interOcular(*b[t]);
    if (iod <= 0) continue;
    double sum = 0;
    for (int j = 0; j < kNumLandmarks; ++j) sum += distance((*a[t])[j], (*b[t])[j]);
    nme.push_back(sum / kNumLandmarks / iod);
  }
  out.framesBoth = static_cast<int>(nme.size());
  if (!nme.empty()) {
    double s = 0;
    for (double v : nme) s += v;
    out.nmeMean = s / nme.size();
    out.nmeMedian = median(nme);
  }
  std::vector<double> ja, jb;
  for (size_t t = 1; t + 1 < a.size(); ++t) {
    if (!a[t - 1] || !a[t] || !a[t + 1] || !b[t - 1] || !b[t] || !b[t + 1]) continue;
    const double iod = interOcular(*b[t]);
    if (iod <= 0) continue;
    ++out.triples;
    for (int j = 0; j < kNumLandmarks; ++j) {
      const cv::Point2f da =
          toPoint2f((*a[t + 1])[j]) - 2.f * toPoint2f((*a[t])[j]) + toPoint2f((*a[t - 1])[j]);
      const cv::Point2f db =
          toPoint2f((*b[t + 1])[j]) - 2.f * toPoint2f((*b[t])[j]) + toPoint2f((*b[t - 1])[j]);
      ja.push_back(std::hypot(da.x, da.y) / iod);
      jb.push_back(std::hypot(db.x, db.y) / iod);
    }
  }
  out.jitter = median(ja);
  out.referenceJitter = median(jb);
  return out;
}

double estimateLagFrames(const LandmarkTrack2d& a, const LandmarkTrack2d& b, int maxLag) {
  assert(a.size() == b.size() && maxLag >= 1);
  const int n = static_cast<int>(a.size());
  std::vector<double> cost(2 * maxLag + 1, std::numeric_limits<double>::infinity());
  for (int lag = -maxLag; lag <= maxLag; ++lag) {
    double sum = 0;
    int count = 0;
    for (int t = 0; t < n; ++t) {
      const int u = t - lag;
      if (u < 0 || u >= n || !a[t] || !b[u]) continue;
      for (int j = 0; j < kNumLandmarks; ++j) {
        const double d = distance((*a[t])[j], (*b[u])[j]);
        sum += d * d;
      }
      ++count;
    }
    if (count > 0) cost[lag + maxLag] = sum / count;
  }
  const int best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  double offset = 0;
  if (best > 0 && best < 2 * maxLag && std::isfinite(cost[best - 1]) && std::isfinite(cost[best + 1])) {
    const double c0 = cost[best - 1], c1 = cost[best], c2 = cost[best + 1];
    const double denom = c0 - 2 * c1 + c2;
    if (denom > 0) offset = 0.5 * (c0 - c2) / denom;
  }
  return best - maxLag + offset;
}

}  // namespace mimic::analysis
