// Control mapping from the unfolded manifold (disk or ball) to appearance space: thesis 4.3.2.
//
// "We fit a mapping from the interface to the appearance space ... the Thin-Plate Spline (TPS)
// approximation ... a tradeoff between the accuracy of interpolation of the known samples and
// the smoothness of the mapping." f(p) = sum_k w_k U(|p - p_k|) + a_0 + A p, fitted to control
// points p_k (the neutral at the origin and each dominant direction at its disk/ball position)
// with values v_k (their appearance vectors), by solving
//     [K + lambda I   P] [W]   [V]
//     [P^T            0] [a] = [0],   P = [1 p_k^T],
// so lambda = 0 interpolates exactly and larger lambda trades accuracy for lower bending
// energy. Kernel U: r^2 log r in 2D (thin plate), -r in 3D and above (polyharmonic, the 3D
// thin-plate kernel), r^3 in 1D. ThinPlateSpline is immutable; evaluate() is const and
// re-entrant. The fitted coefficients are plain matrices, so a model file can store them.
#pragma once

#include <Eigen/Core>

#include "analysis/manifold/expression_manifold.h"

namespace mimic::analysis {

struct ThinPlateSplineData {
  Eigen::MatrixXf centres;  // q x K control points
  Eigen::MatrixXf weights;  // D x K kernel weights
  Eigen::MatrixXf affine;   // D x (q + 1): [a_0, A]
  float lambda = 0.f;
};

class ThinPlateSpline {
 public:
  explicit ThinPlateSpline(ThinPlateSplineData data);
  // `points`: q x K (K >= q + 1, not all on one affine hyperplane); `values`: D x K.
  static ThinPlateSpline fit(const Eigen::MatrixXf& points, const Eigen::MatrixXf& values,
                             float lambda);

  const ThinPlateSplineData& data() const { return data_; }
  int inputDim() const { return static_cast<int>(data_.centres.rows()); }
  int outputDim() const { return static_cast<int>(data_.weights.rows()); }
  Eigen::VectorXf evaluate(const Eigen::VectorXf& point) const;
  // The same into `out` (outputDim() values), without allocating.
  void evaluateInto(const Eigen::Ref<const Eigen::VectorXf>& point,
                    Eigen::Ref<Eigen::VectorXf> out) const;
  // Bending semi-norm trace(W K W^T), proportional to the bending energy (smaller: smoother).
  double bendingEnergy() const;

 private:
  ThinPlateSplineData data_;
};

// The human control map CMh of thesis Figure 4.1: fitted on the neutral (origin) and the
// dominant directions (their `embedding` positions, value neutral + direction), for a fan of
// dimension >= 2.
ThinPlateSpline fitControlMap(const SimplexFanData& fan, float lambda);

}  // namespace mimic::analysis
