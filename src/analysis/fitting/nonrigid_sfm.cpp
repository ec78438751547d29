#include "analysis/fitting/nonrigid_sfm.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>


#include "analysis/aam/pca.h"

namespace mimic::analysis {
namespace {

constexpr int kP = kNumLandmarks;

Eigen::Vector3f point(const Eigen::VectorXf& s, int j) { return s.segment<3>(3 * j); }

float median(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Eigen::Matrix3f kabsch(const Eigen::VectorXf& from, const Eigen::VectorXf& to) {
  Eigen::Matrix3f h = Eigen::Matrix3f::Zero();
  for (int j = 0; j < kP; ++j) h += point(from, j) * point(to, j).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3f> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3f d = Eigen::Matrix3f::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1;
  return svd.matrixV() * d * svd.matrixU().transpose();
}

Eigen::Vector3f centroid(const Eigen::VectorXf& s) {
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  for (int j = 0; j < kP; ++j) c += point(s, j);
  return c / kP;
}

// The mean centred, rotated onto the template (Kabsch) and scaled to RMS radius 1; the states
// follow so that every projection is unchanged.
void fixGauge(Eigen::VectorXf& mean, std::vector<ShapeState>& states, const Eigen::VectorXf& templ) {
  const Eigen::Vector3f c = centroid(mean);
  for (ShapeState& s : states) s.translation += s.scale * (s.rotation * c).head<2>();
  for (int j = 0; j < kP; ++j) mean.segment<3>(3 * j) -= c;
  const Eigen::Matrix3f q = kabsch(mean, templ);
  for (int j = 0; j < kP; ++j) mean.segment<3>(3 * j) = q * mean.segment<3>(3 * j);
  const float rho = std::sqrt(mean.squaredNorm() / kP);
  mean /= rho;
  for (ShapeState& s : states) {
    s.rotation = nearestRotation(s.rotation * q.transpose());
    s.scale *= rho;
  }
}

double reprojectionCost(const Eigen::VectorXf& mean, const std::vector<Eigen::VectorXf>& w,
                        const std::vector<ShapeState>& states) {
  double cost = 0;
  for (size_t f = 0; f < w.size(); ++f) {
    const Eigen::Matrix<float, 2, 3> sr = states[f].scale * states[f].rotation.topRows<2>();
    for (int j = 0; j < kP; ++j)
      cost += (sr * point(mean, j) + states[f].translation - w[f].segment<2>(2 * j)).squaredNorm();
  }
  return cost;
}

// Rigid bundle adjustment: Levenberg-Marquardt over the mean (204) and every frame's pose (6),
// the poses eliminated by the Schur complement. The template depth is a weak prior on the mean.
void rigidBundleAdjust(Eigen::VectorXf& mean, const std::vector<Eigen::VectorXf>& w,
                       std::vector<ShapeState>& states, const Eigen::VectorXf& templ,
                       const NonRigidSfmOptions& opt) {
  const int frames = static_cast<int>(w.size());
  double sumS2 = 0;
  for (const ShapeState& s : states) sumS2 += double(s.scale) * s.scale;
  const double lz = opt.depthPrior * sumS2;
  auto totalCost = [&](const Eigen::VectorXf& m, const std::vector<ShapeState>& st) {
    double c = reprojectionCost(m, w, st);
    for (int j = 0; j < kP; ++j) c += lz * std::pow(double(m(3 * j + 2)) - templ(3 * j + 2), 2);
    return c;
  };
  double cost = totalCost(mean, states);
  double lambda = 1e-4;
  constexpr int kN = 3 * kP;
  std::vector<Eigen::Matrix<double, 6, 6>> u(frames);
  std::vector<Eigen::Matrix<double, 6, kN>> wfj(frames);
  std::vector<Eigen::Matrix<double, 6, 1>> g(frames);
  Eigen::MatrixXd s(kN, kN);
  Eigen::VectorXd h(kN), v3(kN);
  std::vector<ShapeState> trial = states;
  for (int it = 0; it < opt.rigidIterations; ++it) {
    s.setZero();
    h.setZero();
    for (int f = 0; f < frames; ++f) {
      const ShapeState& st = states[f];
      const Eigen::Matrix<double, 2, 3> pr = (st.scale * st.rotation.topRows<2>()).cast<double>();
      u[f].setZero();
      g[f].setZero();
      wfj[f].setZero();
      for (int j = 0; j < kP; ++j) {
        const Eigen::Vector3d y = (st.rotation * point(mean, j)).cast<double>();
        const Eigen::Vector2d r = pr * point(mean, j).cast<double>() +
                                  st.translation.cast<double>() -
                                  w[f].segment<2>(2 * j).cast<double>();
        Eigen::Matrix<double, 2, 6> a;
        const double sc = st.scale;
        a << y.x(), 0, sc * y.z(), -sc * y.y(), 1, 0,  //
            y.y(), -sc * y.z(), 0, sc * y.x(), 0, 1;
        u[f] += a.transpose() * a;
        g[f] += a.transpose() * r;
        wfj[f].block<6, 3>(0, 3 * j) = a.transpose() * pr;
        s.block<3, 3>(3 * j, 3 * j) += pr.transpose() * pr;
        h.segment<3>(3 * j) += pr.transpose() * r;
      }
    }
    for (int j = 0; j < kP; ++j) {
      s(3 * j + 2, 3 * j + 2) += lz;
      h(3 * j + 2) += lz * (double(mean(3 * j + 2)) - templ(3 * j + 2));
    }
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Eigen::MatrixXd reduced = s;
      reduced.diagonal() *= 1 + lambda;
      reduced.diagonal().array() += 1e-9 * sumS2;  // the 7 gauge directions
      Eigen::VectorXd rhs = -h;
      std::vector<Eigen::Matrix<double, 6, 6>> uInv(frames);
      for (int f = 0; f < frames; ++f) {
        Eigen::Matrix<double, 6, 6> uf = u[f];
        uf.diagonal() *= 1 + lambda;
        uInv[f] = uf.inverse();
        const Eigen::Matrix<double, 6, kN> z = uInv[f] * wfj[f];
        reduced.noalias() -= wfj[f].transpose() * z;
        rhs.noalias() += z.transpose() * g[f];
      }
      const Eigen::VectorXd dx = reduced.ldlt().solve(rhs);
      Eigen::VectorXf trialMean = mean + dx.cast<float>();
      for (int f = 0; f < frames; ++f) {
        const Eigen::Matrix<double, 6, 1> dp = -uInv[f] * (g[f] + wfj[f] * dx);
        trial[f] = states[f];
        trial[f].scale += static_cast<float>(dp(0));
        trial[f].rotation = rotationExp(dp.segment<3>(1).cast<float>()) * states[f].rotation;
        trial[f].translation += dp.segment<2>(4).cast<float>();
      }
      const double trialCost = totalCost(trialMean, trial);
      if (trialCost < cost) {
        improved = true;
        const double gain = (cost - trialCost) / cost;
        mean = trialMean;
        states = trial;
        cost = trialCost;
        lambda = std::max(lambda * 0.3, 1e-9);
        if (gain < 1e-7) return;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) return;
  }
}

// Per-frame p given the modes and fixed poses: linear least squares with the shape prior.
void fitParamsFixedPose(const Eigen::VectorXf& mean, const Eigen::MatrixXf& modes,
                        const Eigen::VectorXf& variances, const std::vector<Eigen::VectorXf>& w,
                        std::vector<ShapeState>& states, float noiseFraction) {
  const int k = static_cast<int>(modes.cols());
  Eigen::MatrixXf a(2 * kP, k);
  Eigen::VectorXf b(2 * kP);
  for (size_t f = 0; f < w.size(); ++f) {
    ShapeState& st = states[f];
    const Eigen::Matrix<float, 2, 3> sr = st.scale * st.rotation.topRows<2>();
    for (int j = 0; j < kP; ++j) {
      b.segment<2>(2 * j) = w[f].segment<2>(2 * j) - st.translation - sr * point(mean, j);
      for (int i = 0; i < k; ++i) a.block<2, 1>(2 * j, i) = sr * modes.block<3, 1>(3 * j, i);
    }
    Eigen::MatrixXf n = a.transpose() * a;
    const float sigma2 = std::pow(noiseFraction * st.scale, 2.f);
    for (int i = 0; i < k; ++i) n(i, i) += sigma2 / std::max(variances(i), 1e-12f);
    st.params = n.ldlt().solve(a.transpose() * b);
  }
}

// Per-landmark modes given p and the poses (mean fixed), the depth components ridge-regularised.
void updateModes(const Eigen::VectorXf& mean, Eigen::MatrixXf& modes,
                 const std::vector<Eigen::VectorXf>& w, const std::vector<ShapeState>& states,
                 const NonRigidSfmOptions& opt) {
  const int k = static_cast<int>(modes.cols());
  const int n = 3 * k;
  const int frames = static_cast<int>(w.size());
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(k);
  double sumS2 = 0;
  for (const ShapeState& s : states) {
    sumS2 += double(s.scale) * s.scale;
    for (int i = 0; i < k; ++i) weight(i) += double(s.scale) * s.scale * s.params(i) * s.params(i);
  }
  Eigen::MatrixXd normal(n, n);
  Eigen::VectorXd rhs(n);
  std::vector<Eigen::Matrix<double, 2, 3>> proj(frames);
  std::vector<Eigen::Matrix3d> gram(frames);
  for (int f = 0; f < frames; ++f) {
    proj[f] = (states[f].scale * states[f].rotation.topRows<2>()).cast<double>();
    gram[f] = proj[f].transpose() * proj[f];
  }
  for (int j = 0; j < kP; ++j) {
    normal.setZero();
    rhs.setZero();
    for (int f = 0; f < frames; ++f) {
      const Eigen::Vector2d obs = (w[f].segment<2>(2 * j) - states[f].translation).cast<double>() -
                                  proj[f] * point(mean, j).cast<double>();
      const Eigen::Vector3d gproj = proj[f].transpose() * obs;
      const Eigen::VectorXf& p = states[f].params;
      for (int a = 0; a < k; ++a) {
        rhs.segment<3>(3 * a) += double(p(a)) * gproj;
        for (int b = a; b < k; ++b) normal.block<3, 3>(3 * a, 3 * b) += double(p(a)) * p(b) * gram[f];
      }
    }
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < a; ++b) normal.block<3, 3>(3 * a, 3 * b) = normal.block<3, 3>(3 * b, 3 * a).transpose();
    for (int i = 0; i < k; ++i) {
      const double mw = std::max(weight(i), 1e-9 * sumS2);
      normal.block<3, 3>(3 * i, 3 * i).diagonal() += Eigen::Vector3d(1e-4, 1e-4, opt.modeDepthPrior) * mw;
    }
    const Eigen::VectorXd x = normal.ldlt().solve(rhs);
    for (int i = 0; i < k; ++i) modes.block<3, 1>(3 * j, i) = x.segment<3>(3 * i).cast<float>();
  }
}

// Modes orthonormal (each mode centred: translation is the pose's), p re-expressed, the mean p
// folded into the mean shape, sorted by variance.
void orthonormalise(Eigen::VectorXf& mean, Eigen::MatrixXf& modes, Eigen::VectorXf& variances,
                    std::vector<ShapeState>& states) {
  const int k = static_cast<int>(modes.cols());
  if (k == 0) return;
  const int frames = static_cast<int>(states.size());
  for (int i = 0; i < k; ++i) {
    const Eigen::Vector3f c = centroid(modes.col(i));
    for (int j = 0; j < kP; ++j) modes.block<3, 1>(3 * j, i) -= c;
  }
  Eigen::MatrixXf p(k, frames);
  for (int f = 0; f < frames; ++f) p.col(f) = states[f].params;
  const Eigen::VectorXf pm = p.rowwise().mean();
  mean += modes * pm;
  p.colwise() -= pm;
  // A deformation must not be a rigid motion: the modes lose their parts along the mean's
  // infinitesimal rotations (w x X_j about x, y, z) and its scaling, which belong to the pose.
  // Left in, the fitter can trade pitch for a "nodding" mode (measured on renders of the default
  // head: pitch 4-5 degrees off with the landmarks right).
  Eigen::MatrixXf rigid(3 * kP, 4);
  for (int j = 0; j < kP; ++j) {
    const Eigen::Vector3f x = point(mean, j);
    rigid.block<3, 1>(3 * j, 0) = Eigen::Vector3f(0.f, -x.z(), x.y());  // e_x x X
    rigid.block<3, 1>(3 * j, 1) = Eigen::Vector3f(x.z(), 0.f, -x.x());  // e_y x X
    rigid.block<3, 1>(3 * j, 2) = Eigen::Vector3f(-x.y(), x.x(), 0.f);  // e_z x X
    rigid.block<3, 1>(3 * j, 3) = x;
  }
  Eigen::HouseholderQR<Eigen::MatrixXf> rigidQr(rigid);
  const Eigen::MatrixXf g = rigidQr.householderQ() * Eigen::MatrixXf::Identity(3 * kP, 4);
  modes -= g * (g.transpose() * modes);
  Eigen::HouseholderQR<Eigen::MatrixXf> qr(modes);
  const Eigen::MatrixXf q = qr.householderQ() * Eigen::MatrixXf::Identity(modes.rows(), k);
  const Eigen::MatrixXf r = q.transpose() * modes;
  Eigen::JacobiSVD<Eigen::MatrixXf> svd(r * p, Eigen::ComputeThinU);
  Eigen::MatrixXf u = svd.matrixU();
  Eigen::MatrixXf out = q * u;
  for (int i = 0; i < k; ++i) {
    Eigen::Index arg;
    out.col(i).cwiseAbs().maxCoeff(&arg);
    if (out(arg, i) < 0) {
      out.col(i) *= -1;
      u.col(i) *= -1;
    }
  }
  const Eigen::MatrixXf newP = u.transpose() * r * p;
  modes = out;
  variances = (svd.singularValues().array().square() / std::max(1, frames - 1)).matrix();
  for (int f = 0; f < frames; ++f) states[f].params = newP.col(f);
}

void fitAll(const ShapeModel3D& model, const std::vector<Eigen::VectorXf>& w,
            std::vector<ShapeState>& states, bool rigid, std::vector<float>* rms = nullptr) {
  ShapeFitScratch scratch;
  ShapeFitOptions o;
  o.rigidOnly = rigid;
  o.maxIterations = 10;
  if (rms) rms->resize(w.size());
  for (size_t f = 0; f < w.size(); ++f) {
    if (states[f].params.size() != model.numModes()) states[f].params = Eigen::VectorXf::Zero(model.numModes());
    const float e = model.fit(w[f], states[f], scratch, o);
    if (rms) (*rms)[f] = e;
  }
}

}  // namespace

Eigen::VectorXf normaliseShape3d(const Eigen::VectorXf& shape) {
  Eigen::VectorXf s = shape;
  const Eigen::Vector3f c = centroid(s);
  for (int j = 0; j < kP; ++j) s.segment<3>(3 * j) -= c;
  return s / std::sqrt(s.squaredNorm() / kP);
}

core::Result<NonRigidSfmResult> buildShapeModel3D(const std::vector<Eigen::VectorXf>& tracks,
                                                  const Eigen::VectorXf& templateShape,
                                                  const NonRigidSfmOptions& opt) {
  constexpr int kMinFrames = 10;
  if (static_cast<int>(tracks.size()) < kMinFrames)
    return core::fail("need at least " + std::to_string(kMinFrames) +
                      " frames of landmarks for the 3D shape model, got " +
                      std::to_string(tracks.size()));
  NonRigidSfmResult out;
  const int total = static_cast<int>(tracks.size());
  const int used = std::min(total, std::max(kMinFrames, opt.maxFrames));
  for (int i = 0; i < used; ++i) out.frames.push_back(static_cast<int>(int64_t(i) * total / used));
  std::vector<Eigen::VectorXf> w;
  for (int i : out.frames) w.push_back(tracks[i]);

  // Start: the 2D Procrustes mean with the template's depth (scaled with it). The gauge and
  // the depth prior are the template itself: yaw = pitch = roll = 0 is the template facing the
  // camera upright, whatever the first frame's orientation (which the Procrustes mean inherits).
  Eigen::MatrixXf shapes(2 * kP, static_cast<Eigen::Index>(w.size()));
  for (size_t f = 0; f < w.size(); ++f) shapes.col(static_cast<Eigen::Index>(f)) = w[f];
  const Eigen::VectorXf mean2d = generalisedProcrustes(shapes).meanShape;
  const Eigen::VectorXf templ = normaliseShape3d(templateShape);
  Eigen::VectorXf txy(2 * kP);
  for (int j = 0; j < kP; ++j) txy.segment<2>(2 * j) = templ.segment<2>(3 * j);
  const float depthScale = alignSimilarity(txy, mean2d).scale();
  Eigen::VectorXf mean(3 * kP);
  for (int j = 0; j < kP; ++j)
    mean.segment<3>(3 * j) << mean2d.segment<2>(2 * j), templ(3 * j + 2) * depthScale;
  mean = normaliseShape3d(mean);

  // Rigid stage: per-frame poses, outliers out, bundle adjustment of mean and poses.
  std::vector<ShapeState> states(w.size());
  std::vector<float> rms;
  {
    const ShapeModel3D rigid(ShapeModel3DData{mean, Eigen::MatrixXf(3 * kP, 0), Eigen::VectorXf(0)});
    for (size_t f = 0; f < w.size(); ++f) states[f] = rigid.similarityStart(w[f]);
    fitAll(rigid, w, states, true, &rms);
    fixGauge(mean, states, templ);
  }
  const float limit = 3.f * median(rms);
  {
    std::vector<int> keptFrames;
    std::vector<Eigen::VectorXf> keptW;
    std::vector<ShapeState> keptStates;
    for (size_t f = 0; f < w.size(); ++f)
      if (rms[f] <= limit) {
        keptFrames.push_back(out.frames[f]);
        keptW.push_back(w[f]);
        keptStates.push_back(states[f]);
      }
    if (static_cast<int>(keptW.size()) >= kMinFrames) {
      out.frames = std::move(keptFrames);
      w = std::move(keptW);
      states = std::move(keptStates);
    }
  }
  rigidBundleAdjust(mean, w, states, templ, opt);
  fixGauge(mean, states, templ);

  // Non-rigid stage, mean and poses held: modes from the residuals lifted to 3D (zero depth in
  // the camera frame), then alternate p (per frame) and the modes (per landmark).
  Eigen::MatrixXf modes(3 * kP, 0);
  Eigen::VectorXf variances(0);
  if (opt.maxModes > 0) {
    Eigen::MatrixXf lifted(3 * kP, static_cast<Eigen::Index>(w.size()));
    for (size_t f = 0; f < w.size(); ++f) {
      const ShapeState& s = states[f];
      for (int j = 0; j < kP; ++j) {
        const Eigen::Vector3f y = s.rotation * point(mean, j);
        const Eigen::Vector2f r = (w[f].segment<2>(2 * j) - s.translation) / s.scale - y.head<2>();
        lifted.block<3, 1>(3 * j, static_cast<Eigen::Index>(f)) =
            s.rotation.transpose() * Eigen::Vector3f(r.x(), r.y(), 0.f);
      }
    }
    const Pca pca = computePca(lifted, 0.999f, opt.maxModes);
    modes = pca.modes;
    variances = pca.variances;
    for (size_t f = 0; f < w.size(); ++f)
      states[f].params = pca.project(lifted.col(static_cast<Eigen::Index>(f)));
    for (int it = 0; it < opt.nonRigidIterations && modes.cols() > 0; ++it) {
      updateModes(mean, modes, w, states, opt);
      orthonormalise(mean, modes, variances, states);
      fitParamsFixedPose(mean, modes, variances, w, states, ShapeFitOptions{}.noiseFraction);
    }
    // Keep the modes that carry varianceFraction of the deformation variance.
    const float totalVariance = variances.sum();
    int keep = 0;
    float acc = 0;
    while (keep < variances.size() && (totalVariance <= 0 || acc < opt.varianceFraction * totalVariance))
      acc += variances(keep++);
    modes.conservativeResize(Eigen::NoChange, keep);
    variances.conservativeResize(keep);
    for (ShapeState& s : states) s.params.conservativeResize(keep);
  }
  out.model = ShapeModel3DData{mean, modes, variances};
  // Final per-frame states: pose and deformation together, with the prior.
  fitAll(ShapeModel3D(out.model), w, states, false, &rms);
  out.states = std::move(states);
  out.rmsPx = median(rms);
  return out;
}

}  // namespace mimic::analysis
