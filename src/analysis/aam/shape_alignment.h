// 68-point shapes as vectors, similarity alignment and generalised Procrustes analysis.
//
// Thesis 3.1.1: "the procedure removes translational, rotational and scaling differences ... to
// ensure that only non-rigid deformation ... are modeled by PCA". Shapes are stored as
// interleaved vectors (x0, y0, x1, y1, ...) so the PCA sees one 2*68 vector per face.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/types.hpp>
#include <vector>

#include "analysis/landmarks/shape68.h"  // Shape68 and its vectors (toShapeVector, toShape68)

namespace mimic::analysis {

// x' = scale * R(angle) * x + t, as the 2x2 block a = s cos, b = s sin plus translation.
struct Similarity2D {
  float a = 1.f, b = 0.f, tx = 0.f, ty = 0.f;
  Eigen::VectorXf apply(const Eigen::VectorXf& shape) const;
  Similarity2D inverse() const;
  float scale() const;
};

// The similarity that maps `from` onto `to` in the least-squares sense (both interleaved 2D
// shapes of equal size; `from` must not be a single point).
Similarity2D alignSimilarity(const Eigen::VectorXf& from, const Eigen::VectorXf& to);

struct ProcrustesResult {
  Eigen::VectorXf meanShape;   // centred at the origin, unit Frobenius norm
  Eigen::MatrixXf aligned;     // 2P x N: every input aligned onto meanShape
  int iterations = 0;
};

// Generalised Procrustes analysis (Cootes' iterative scheme): align all shapes to the current
// mean by similarity, re-estimate the mean, normalise it (centred, unit norm, orientation of
// the first shape), until the mean moves less than `tolerance`. No tangent-space projection.
ProcrustesResult generalisedProcrustes(const Eigen::MatrixXf& shapes, int maxIterations = 20,
                                       float tolerance = 1e-6f);

}  // namespace mimic::analysis
