#include "analysis/manifold/control_map.h"

#include <Eigen/Dense>
#include <cassert>
#include <cmath>

namespace mimic::analysis {

namespace {

// Signed so that the kernel is conditionally positive definite (r^3, r^2 log r, -r): then
// w^T K w is the (positive) bending semi-norm and K + lambda I regularises it.
double kernel(double r, int q) {
  if (r <= 0) return 0;
  if (q == 1) return r * r * r;
  if (q == 2) return r * r * std::log(r);
  return -r;
}

}  // namespace

ThinPlateSpline::ThinPlateSpline(ThinPlateSplineData data) : data_(std::move(data)) {
  assert(data_.weights.cols() == data_.centres.cols());
  assert(data_.affine.cols() == data_.centres.rows() + 1);
}

ThinPlateSpline ThinPlateSpline::fit(const Eigen::MatrixXf& points, const Eigen::MatrixXf& values,
                                     float lambda) {
  const int q = static_cast<int>(points.rows());
  const int k = static_cast<int>(points.cols());
  const int d = static_cast<int>(values.rows());
  assert(values.cols() == k && k >= q + 1 && lambda >= 0.f);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(k + q + 1, k + q + 1);
  const Eigen::MatrixXd p = points.cast<double>();
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) a(i, j) = kernel((p.col(i) - p.col(j)).norm(), q);
    a(i, i) += lambda;
    a(i, k) = a(k, i) = 1.0;
    for (int c = 0; c < q; ++c) a(i, k + 1 + c) = a(k + 1 + c, i) = p(c, i);
  }
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(k + q + 1, d);
  rhs.topRows(k) = values.cast<double>().transpose();
  const Eigen::MatrixXd x = a.fullPivLu().solve(rhs);
  ThinPlateSplineData data;
  data.centres = points;
  data.weights = x.topRows(k).transpose().cast<float>();
  data.affine = x.bottomRows(q + 1).transpose().cast<float>();
  data.lambda = lambda;
  return ThinPlateSpline(std::move(data));
}

Eigen::VectorXf ThinPlateSpline::evaluate(const Eigen::VectorXf& point) const {
  Eigen::VectorXf out(outputDim());
  evaluateInto(point, out);
  return out;
}

void ThinPlateSpline::evaluateInto(const Eigen::Ref<const Eigen::VectorXf>& point,
                                   Eigen::Ref<Eigen::VectorXf> out) const {
  const int q = inputDim();
  assert(point.size() == q && "ThinPlateSpline::evaluate: wrong input dimension");
  assert(out.size() == outputDim() && "ThinPlateSpline::evaluateInto: wrong output size");
  out = data_.affine.col(0);
  out.noalias() += data_.affine.rightCols(q) * point;
  for (Eigen::Index i = 0; i < data_.centres.cols(); ++i)
    out += data_.weights.col(i) *
           static_cast<float>(kernel((point - data_.centres.col(i)).norm(), q));
}

double ThinPlateSpline::bendingEnergy() const {
  const int q = inputDim();
  const Eigen::Index k = data_.centres.cols();
  Eigen::MatrixXd km(k, k);
  for (Eigen::Index i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < k; ++j)
      km(i, j) = kernel((data_.centres.col(i) - data_.centres.col(j)).norm(), q);
  const Eigen::MatrixXd w = data_.weights.cast<double>();
  return (w * km * w.transpose()).trace();
}

ThinPlateSpline fitControlMap(const SimplexFanData& fan, float lambda) {
  assert(fan.dimension >= 2 && "fitControlMap: needs a disk or a ball");
  const Eigen::Index nd = fan.directions.cols();
  Eigen::MatrixXf points = Eigen::MatrixXf::Zero(fan.embedding.rows(), nd + 1);
  Eigen::MatrixXf values(fan.neutral.size(), nd + 1);
  values.col(0) = fan.neutral;
  for (Eigen::Index i = 0; i < nd; ++i) {
    points.col(i + 1) = fan.embedding.col(i);
    values.col(i + 1) = fan.neutral + fan.directions.col(i);
  }
  return ThinPlateSpline::fit(points, values, lambda);
}

}  // namespace mimic::analysis
