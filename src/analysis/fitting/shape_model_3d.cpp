#include "analysis/fitting/shape_model_3d.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace mimic::analysis {

HeadPose ShapeState::pose() const {
  HeadPose p;
  anglesFromRotation(rotation, p.yawDeg, p.pitchDeg, p.rollDeg);
  p.scale = scale;
  p.txPx = translation.x();
  p.tyPx = translation.y();
  return p;
}

ShapeModel3D::ShapeModel3D(ShapeModel3DData data) : data_(std::move(data)) {
  assert(data_.mean.size() == 3 * kNumLandmarks && "ShapeModel3D: mean must have 204 values");
  assert(data_.modes.rows() == data_.mean.size() &&
         data_.variances.size() == data_.modes.cols() && "ShapeModel3D: inconsistent modes");
}

void ShapeModel3D::shape3d(const Eigen::VectorXf& params, Eigen::VectorXf& out) const {
  assert(params.size() == numModes());
  out.resize(data_.mean.size());
  out = data_.mean;
  if (numModes() > 0) out.noalias() += data_.modes * params;
}

void ShapeModel3D::project(const ShapeState& state, Eigen::VectorXf& outPx) const {
  Eigen::VectorXf x;
  project(state, outPx, x);
}

void ShapeModel3D::project(const ShapeState& state, Eigen::VectorXf& outPx,
                           Eigen::VectorXf& x) const {
  shape3d(state.params, x);
  outPx.resize(2 * kNumLandmarks);
  const Eigen::Matrix<float, 2, 3> sr = state.scale * state.rotation.topRows<2>();
  for (int j = 0; j < kNumLandmarks; ++j)
    outPx.segment<2>(2 * j) = sr * x.segment<3>(3 * j) + state.translation;
}

Shape68 ShapeModel3D::projectLandmarks(const ShapeState& state) const {
  Eigen::VectorXf px;
  project(state, px);
  return toShape68(px);
}

Eigen::VectorXf ShapeModel3D::frontal(const Eigen::VectorXf& params) const {
  Eigen::VectorXf x;
  shape3d(params, x);
  Eigen::VectorXf out(2 * kNumLandmarks);
  for (int j = 0; j < kNumLandmarks; ++j) out.segment<2>(2 * j) = x.segment<2>(3 * j);
  return out;
}

ShapeState ShapeModel3D::similarityStart(const Eigen::VectorXf& pointsPx) const {
  const Similarity2D s = alignSimilarity(frontal(Eigen::VectorXf::Zero(numModes())), pointsPx);
  ShapeState state;
  state.scale = s.scale();
  const float angle = std::atan2(s.b, s.a);
  state.rotation = rotationExp(Eigen::Vector3f(0, 0, angle));
  state.translation = {s.tx, s.ty};
  state.params = Eigen::VectorXf::Zero(numModes());
  return state;
}

ShapeState ShapeModel3D::fitLandmarks(const Eigen::VectorXf& pointsPx,
                                      ShapeFitScratch& scratch) const {
  ShapeState state = similarityStart(pointsPx);
  ShapeFitOptions options;
  options.maxIterations = kLandmarkFitIterations;
  fit(pointsPx, state, scratch, options);
  return state;
}

float ShapeModel3D::fit(const Eigen::VectorXf& w, ShapeState& state, ShapeFitScratch& sc,
                        const ShapeFitOptions& options) const {
  assert(w.size() == 2 * kNumLandmarks && state.params.size() == numModes());
  const int k = options.rigidOnly ? 0 : numModes();
  const int n = 6 + k;
  const int m = 2 * kNumLandmarks;
  sc.jacobian.resize(m, n);
  sc.normal.resize(n, n);
  sc.residual.resize(m);
  sc.rhs.resize(n);
  sc.delta.resize(n);
  sc.diagonal.resize(n);
  sc.trialResidual.resize(m);

  // Cost = ||r||^2 + sum_k rho_k p_k^2 with rho_k = sigma^2 / variance_k.
  auto evaluate = [&](const ShapeState& s, Eigen::VectorXf& r) {
    shape3d(s.params, sc.shape);
    const Eigen::Matrix<float, 2, 3> sr = s.scale * s.rotation.topRows<2>();
    for (int j = 0; j < kNumLandmarks; ++j)
      r.segment<2>(2 * j) = sr * sc.shape.segment<3>(3 * j) + s.translation - w.segment<2>(2 * j);
    float cost = r.squaredNorm();
    const float sigma2 = std::pow(options.noiseFraction * s.scale, 2.f);
    for (int i = 0; i < k; ++i)
      cost += sigma2 / std::max(data_.variances(i), 1e-12f) * s.params(i) * s.params(i);
    return cost;
  };

  float cost = evaluate(state, sc.residual);
  float lambda = 1e-3f;
  ShapeState& trial = sc.trial;
  Eigen::VectorXf& trialResidual = sc.trialResidual;
  for (int it = 0; it < options.maxIterations; ++it) {
    // Jacobian at the current state (sc.shape holds X(p) from the last evaluate of `state`).
    shape3d(state.params, sc.shape);
    const float s = state.scale;
    for (int j = 0; j < kNumLandmarks; ++j) {
      const Eigen::Vector3f y = state.rotation * sc.shape.segment<3>(3 * j);
      auto jx = sc.jacobian.row(2 * j);
      auto jy = sc.jacobian.row(2 * j + 1);
      jx(0) = y.x();
      jy(0) = y.y();
      // Left perturbation R <- exp([w]x) R: d(Y)/dw = -[Y]x.
      jx(1) = 0;
      jx(2) = s * y.z();
      jx(3) = -s * y.y();
      jy(1) = -s * y.z();
      jy(2) = 0;
      jy(3) = s * y.x();
      jx(4) = 1;
      jx(5) = 0;
      jy(4) = 0;
      jy(5) = 1;
      for (int i = 0; i < k; ++i) {
        const Eigen::Vector2f d =
            s * (state.rotation.topRows<2>() * data_.modes.block<3, 1>(3 * j, i));
        jx(6 + i) = d.x();
        jy(6 + i) = d.y();
      }
    }
    sc.normal.noalias() = sc.jacobian.transpose() * sc.jacobian;
    sc.rhs.noalias() = -sc.jacobian.transpose() * sc.residual;
    const float sigma2 = std::pow(options.noiseFraction * s, 2.f);
    for (int i = 0; i < k; ++i) {
      const float rho = sigma2 / std::max(data_.variances(i), 1e-12f);
      sc.normal(6 + i, 6 + i) += rho;
      sc.rhs(6 + i) -= rho * state.params(i);
    }
    bool improved = false;
    for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
      Eigen::MatrixXf& a = sc.normal;
      sc.diagonal = a.diagonal();
      a.diagonal() += lambda * sc.diagonal.cwiseMax(1e-9f);
      sc.solver.compute(a);
      sc.delta = sc.solver.solve(sc.rhs);
      a.diagonal() = sc.diagonal;
      trial.scale = state.scale + sc.delta(0);
      trial.rotation = rotationExp(sc.delta.segment<3>(1)) * state.rotation;
      trial.translation = state.translation + sc.delta.segment<2>(4);
      trial.params = state.params;
      if (k > 0) trial.params.head(k) += sc.delta.tail(k);
      const float trialCost = trial.scale > 0 ? evaluate(trial, trialResidual) : cost * 2 + 1;
      if (trialCost <= cost) {
        improved = true;
        const float moved = (trialResidual - sc.residual).cwiseAbs().maxCoeff();
        state = trial;
        sc.residual = trialResidual;
        cost = trialCost;
        lambda = std::max(lambda * 0.3f, 1e-7f);
        if (moved < options.tolerancePx) return std::sqrt(sc.residual.squaredNorm() / kNumLandmarks);
      } else {
        lambda *= 10.f;
      }
    }
    if (!improved) break;
  }
  return std::sqrt(sc.residual.squaredNorm() / kNumLandmarks);
}

}  // namespace mimic::analysis
