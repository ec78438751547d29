// Convex hull vertices and facets in any dimension: a thin wrapper over Qhull (libqhull-dev),
// plus the extreme points found by random projections.
//
// Thesis 3.2.2.1 detects the extreme expressions as the convex-hull samples in the first ~8
// appearance dimensions. Both functions are re-entrant (each call owns its Qhull instance).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/error.h"

namespace mimic::analysis {

struct ConvexHull {
  std::vector<int> vertices;               // indices of the input points on the hull, sorted
  std::vector<std::vector<int>> facets;    // triangulated facets (d indices each, option Qt)
};

// Exact hull of the columns of `points` (d x N, d >= 2, N >= d + 1). Fails with Qhull's message
// when the input is degenerate (flat) or Qhull cannot run.
core::Result<ConvexHull> convexHull(const Eigen::MatrixXd& points);

// Extreme points by random projections: for `numProjections` directions drawn uniformly on
// the unit sphere (seeded), the point with the largest projection is a hull vertex (the
// maximiser of a linear function over a finite set is one). Returns, per input point, how many
// projections it maximised (0 for points that are not found); every point with a non-zero
// count is a hull vertex. The count is proportional to the point's normal-cone solid angle:
// prominent extremes get large counts, noise on a flat part of the hull small ones.
std::vector<int> extremePointCounts(const Eigen::MatrixXf& points, int numProjections,
                                    uint64_t seed);

}  // namespace mimic::analysis
