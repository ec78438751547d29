#include "analysis/manifold/convex_hull.h"

#include <algorithm>
#include <cassert>
#include <random>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace mimic::analysis {

core::Result<ConvexHull> convexHull(const Eigen::MatrixXd& points) {
  const int d = static_cast<int>(points.rows());
  const int n = static_cast<int>(points.cols());
  if (d < 2 || n < d + 1)
    return core::fail("convex hull: need at least " + std::to_string(d + 1) + " points in " +
                      std::to_string(d) + "D, got " + std::to_string(n));
  ConvexHull hull;
  // The reentrant C API: libqhullcpp's headers do not compile as C++20.
  char* messages = nullptr;
  size_t messagesSize = 0;
  FILE* err = open_memstream(&messages, &messagesSize);
  qhT qhStorage;
  qhT* qh = &qhStorage;
  qh_zero(qh, err);
  Eigen::MatrixXd contiguous = points;  // column-major: one point per column
  char options[32];
  std::snprintf(options, sizeof options, "qhull Qt%s", d >= 5 ? " Qx" : "");
  const int code = qh_new_qhull(qh, d, n, contiguous.data(), False, options, nullptr, err);
  if (code == 0) {
    facetT* facet;
    vertexT* vertex;
    vertexT** vertexp;
    FORALLvertices { hull.vertices.push_back(qh_pointid(qh, vertex->point)); }
    FORALLfacets {
      std::vector<int> f;
      FOREACHvertex_(facet->vertices) { f.push_back(qh_pointid(qh, vertex->point)); }
      hull.facets.push_back(std::move(f));
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  std::fclose(err);
  const std::string text = messages ? std::string(messages, messagesSize) : std::string();
  std::free(messages);
  if (code != 0) {
    const size_t eol = text.find('\n', text.find_first_not_of('\n') == std::string::npos ? 0 : text.find_first_not_of('\n'));
    return core::fail("convex hull: qhull failed (code " + std::to_string(code) + "): " +
                      text.substr(0, std::min<size_t>(eol, 200)));
  }
  std::sort(hull.vertices.begin(), hull.vertices.end());
  return hull;
}

std::vector<int> extremePointCounts(const Eigen::MatrixXf& points, int numProjections,
                                    uint64_t seed) {
  const Eigen::Index d = points.rows(), n = points.cols();
  assert(d >= 1 && n >= 1 && numProjections >= 1);
  std::vector<int> counts(static_cast<size_t>(n), 0);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n01;
  constexpr int kBatch = 256;
  Eigen::MatrixXf u(d, kBatch);
  for (int done = 0; done < numProjections; done += kBatch) {
    const int b = std::min(kBatch, numProjections - done);
    for (int j = 0; j < b; ++j)
      for (Eigen::Index i = 0; i < d; ++i) u(i, j) = n01(rng);
    const Eigen::MatrixXf proj = points.transpose() * u.leftCols(b);  // N x b
    for (int j = 0; j < b; ++j) {
      Eigen::Index arg;
      proj.col(j).maxCoeff(&arg);
      ++counts[static_cast<size_t>(arg)];
    }
  }
  return counts;
}

}  // namespace mimic::analysis
