#include "analysis/aam/shape_alignment.h"

#include <cassert>
#include <cmath>

#include "analysis/aam/similarity_fit.h"

namespace mimic::analysis {

Eigen::VectorXf Similarity2D::apply(const Eigen::VectorXf& shape) const {
  Eigen::VectorXf out(shape.size());
  for (Eigen::Index i = 0; i + 1 < shape.size(); i += 2) {
    const float x = shape(i), y = shape(i + 1);
    out(i) = a * x - b * y + tx;
    out(i + 1) = b * x + a * y + ty;
  }
  return out;
}

Similarity2D Similarity2D::inverse() const {
  const float d = a * a + b * b;
  Similarity2D inv;
  inv.a = a / d;
  inv.b = -b / d;
  inv.tx = -(inv.a * tx - inv.b * ty);
  inv.ty = -(inv.b * tx + inv.a * ty);
  return inv;
}

float Similarity2D::scale() const { return std::sqrt(a * a + b * b); }

Similarity2D alignSimilarity(const Eigen::VectorXf& from, const Eigen::VectorXf& to) {
  assert(from.size() == to.size() && from.size() % 2 == 0);
  auto point = [](const Eigen::VectorXf& v) {
    return [&v](Eigen::Index i) -> Eigen::Vector2d { return {v(2 * i), v(2 * i + 1)}; };
  };
  const SimilarityFit fit = fitSimilarityLeastSquares(from.size() / 2, point(from), point(to));
  assert(fit.spread > 0 && "alignSimilarity: degenerate source shape");
  Similarity2D s;
  s.a = static_cast<float>(fit.a);
  s.b = static_cast<float>(fit.b);
  s.tx = static_cast<float>(fit.meanTo.x() - (s.a * fit.meanFrom.x() - s.b * fit.meanFrom.y()));
  s.ty = static_cast<float>(fit.meanTo.y() - (s.b * fit.meanFrom.x() + s.a * fit.meanFrom.y()));
  return s;
}

namespace {

Eigen::VectorXf centredUnit(const Eigen::VectorXf& shape) {
  Eigen::VectorXf c = shape;
  const Eigen::Index p = shape.size() / 2;
  float mx = 0, my = 0;
  for (Eigen::Index i = 0; i < p; ++i) {
    mx += shape(2 * i);
    my += shape(2 * i + 1);
  }
  mx /= p;
  my /= p;
  for (Eigen::Index i = 0; i < p; ++i) {
    c(2 * i) -= mx;
    c(2 * i + 1) -= my;
  }
  return c / c.norm();
}

}  // namespace

ProcrustesResult generalisedProcrustes(const Eigen::MatrixXf& shapes, int maxIterations,
                                       float tolerance) {
  assert(shapes.cols() >= 1 && shapes.rows() % 2 == 0);
  ProcrustesResult r;
  const Eigen::VectorXf reference = centredUnit(shapes.col(0));
  r.meanShape = reference;
  r.aligned.resize(shapes.rows(), shapes.cols());
  for (int it = 0; it < maxIterations; ++it) {
    for (Eigen::Index k = 0; k < shapes.cols(); ++k)
      r.aligned.col(k) = alignSimilarity(shapes.col(k), r.meanShape).apply(shapes.col(k));
    // Fix the gauge: the new mean is centred, unit norm and rotated onto the first shape.
    Eigen::VectorXf mean = centredUnit(r.aligned.rowwise().mean());
    mean = centredUnit(alignSimilarity(mean, reference).apply(mean));
    const float change = (mean - r.meanShape).norm();
    r.meanShape = mean;
    r.iterations = it + 1;
    if (change < tolerance) break;
  }
  for (Eigen::Index k = 0; k < shapes.cols(); ++k)
    r.aligned.col(k) = alignSimilarity(shapes.col(k), r.meanShape).apply(shapes.col(k));
  return r;
}

}  // namespace mimic::analysis
