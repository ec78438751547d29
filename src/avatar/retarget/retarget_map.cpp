#include "avatar/retarget/retarget_map.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "avatar/motion/motion_signals.h"

namespace mimic::avatar {
namespace {

constexpr int kSolvePasses = 4;        // warm-started solves per face when building (x sweeps)
constexpr int kMaxHeldOutFaces = 400;  // spread evenly over the corpus

Shape68 canonical(const analysis::Shape68& px) {
  Shape68 s = px;
  const Similarity f = canonicalFrame(s);
  for (int i = 0; i < kMarkers; ++i) s[i] = f.apply(s[i]);
  return s;
}

// Independent (cold-started) solve, iterated to convergence for the offline build.
Eigen::VectorXf solvePose(const analysis::Shape68& facePx, const analysis::Shape68& neutralPx,
                          LandmarkRetargeter& retargeter) {
  std::vector<float> w(static_cast<size_t>(retargeter.channelCount()), 0.f);
  retargeter.resetWarmStart();
  for (int pass = 0; pass < kSolvePasses; ++pass) solveAvatarPose(facePx, neutralPx, retargeter, w);
  retargeter.resetWarmStart();
  return Eigen::Map<const Eigen::VectorXf>(w.data(), static_cast<Eigen::Index>(w.size()));
}

}  // namespace

double adjustedR2(double residualSS, double totalSS, int samples, int regressors) {
  const double r2 = 1.0 - residualSS / totalSS;
  return 1.0 - (1.0 - r2) * (samples - 1) / static_cast<double>(samples - regressors - 1);
}

void solveAvatarPose(const analysis::Shape68& facePx, const analysis::Shape68& neutralPx,
                     LandmarkRetargeter& retargeter, std::span<float> weights) {
  const Shape68 face = canonical(facePx), neutral = canonical(neutralPx);
  Shape68 d{};
  for (int i = 0; i < kMarkers; ++i) d[i] = face[i] - neutral[i];
  retargeter.solve(d, weights);
}

namespace {

core::Result<void> checkPersonModel(const analysis::PersonModel& person) {
  const std::vector<int>& db = person.reducedDatabase.frames;
  if (db.size() < 3)
    return core::fail("retargeting: the person model's reduced database has " +
                      std::to_string(db.size()) + " faces (at least 3 are needed)");
  if (person.manifold.neutral.size() != person.corpus.rows() ||
      person.manifold.embedding.rows() != 2)
    return core::fail("retargeting: the person model has no 2D expression manifold");
  for (int f : db)
    if (f < 0 || f >= person.corpus.cols())
      return core::fail("retargeting: reduced database frame " + std::to_string(f) +
                        " is outside the corpus");
  return {};
}

// 1. The avatar's poses of the reduced database (channels x faces).
Eigen::MatrixXf solveDatabasePoses(const analysis::PersonModel& person,
                                   const analysis::AamModel& aam,
                                   const analysis::Shape68& neutralShape,
                                   LandmarkRetargeter& retargeter) {
  const std::vector<int>& db = person.reducedDatabase.frames;
  Eigen::MatrixXf poses(retargeter.channelCount(), static_cast<Eigen::Index>(db.size()));
  for (size_t j = 0; j < db.size(); ++j)
    poses.col(static_cast<Eigen::Index>(j)) =
        solvePose(aam.synthesizeShape(person.corpus.col(db[j])), neutralShape, retargeter);
  return poses;
}

// The ACD curve of the least-squares fits of Y (m x modes) on the first n = 1..nMax columns of
// X (m x N_a).
std::vector<AcdPoint> fitAcdCurve(const Eigen::MatrixXf& X, const Eigen::MatrixXf& Y, int nMax) {
  const int m = static_cast<int>(Y.rows());
  const int modes = static_cast<int>(Y.cols());
  Eigen::VectorXd totalSS(modes);
  for (int k = 0; k < modes; ++k)
    totalSS(k) = (Y.col(k).array() - Y.col(k).mean()).cast<double>().square().sum();
  std::vector<AcdPoint> curve;
  for (int n = 1; n <= nMax; ++n) {
    const Eigen::MatrixXf coef = X.leftCols(n).colPivHouseholderQr().solve(Y);  // n x modes
    const Eigen::MatrixXf residual = Y - X.leftCols(n) * coef;
    AcdPoint point;
    point.regressors = n;
    double weighted = 0;
    for (int k = 0; k < modes; ++k) {
      const double rss = residual.col(k).cast<double>().squaredNorm();
      const double acd = totalSS(k) > 0 ? adjustedR2(rss, totalSS(k), m, n) : 1.0;
      point.acd.push_back(acd);
      weighted += acd * totalSS(k);
    }
    point.meanAcd = weighted / std::max(totalSS.sum(), 1e-300);
    curve.push_back(std::move(point));
  }
  return curve;
}

// Saturation: the smallest n that the next acdLookahead regressors improve by less than
// acdSaturation (Figure 4.3: the curve rises steeply, then flattens; a late bump from
// regressors close to the sample count is overfitting, not a better model). Requires a
// non-empty curve; its last n when it never saturates.
int saturatedRegressors(const std::vector<AcdPoint>& curve, const RetargetMapOptions& options) {
  for (size_t i = 0; i < curve.size(); ++i) {
    double gain = -1e300;
    for (size_t j = i + 1; j < curve.size() && j <= i + options.acdLookahead; ++j)
      gain = std::max(gain, curve[j].meanAcd - curve[i].meanAcd);
    if (gain < options.acdSaturation) return curve[i].regressors;
  }
  return curve.back().regressors;
}

}  // namespace

core::Result<RetargetMap> RetargetMap::build(const analysis::PersonModel& person,
                                             const analysis::AamModel& aam,
                                             LandmarkRetargeter& retargeter,
                                             const RetargetMapOptions& options) {
  if (auto valid = checkPersonModel(person); !valid) return std::unexpected(valid.error());
  RetargetMap map;
  map.channels_ = retargeter.channelCount();
  map.databaseSize_ = static_cast<int>(person.reducedDatabase.frames.size());
  const analysis::Shape68 neutralShape = aam.synthesizeShape(person.manifold.neutral);

  map.poses_ = solveDatabasePoses(person, aam, neutralShape, retargeter);  // 1.
  const Eigen::VectorXf neutralPose = solvePose(neutralShape, neutralShape, retargeter);
  auto ca = map.fitAvatarSpace(neutralPose, options.pcaVariance);  // 2.
  if (!ca) return std::unexpected(ca.error());
  if (auto fitted = map.fitMap(person, *ca, options); !fitted)  // 3.
    return std::unexpected(fitted.error());
  map.measureHeldOut(person, aam, neutralShape, neutralPose, retargeter);  // 4.
  map.fitCma(person, aam, neutralShape, retargeter);                       // 5.
  return map;
}

// 2. Avatar appearance space: PCA of the poses.
core::Result<Eigen::MatrixXf> RetargetMap::fitAvatarSpace(const Eigen::VectorXf& neutralPose,
                                                          double pcaVariance) {
  const int m = databaseSize_;
  poseMean_ = poses_.rowwise().mean();
  const Eigen::MatrixXf centred = poses_.colwise() - poseMean_;
  Eigen::BDCSVD<Eigen::MatrixXf> svd(centred, Eigen::ComputeThinU);
  const Eigen::VectorXf sv2 = svd.singularValues().array().square();
  const double total = sv2.sum();
  if (total <= 1e-12)
    return core::fail("retargeting: the avatar's poses of the reduced database do not vary "
                      "(its morphs do not move its landmarks like the person's face)");
  int modes = 0;
  for (double acc = 0;
       modes < std::min<int>(m - 1, static_cast<int>(sv2.size())) && acc < pcaVariance * total;)
    acc += sv2(modes++);
  modes_ = svd.matrixU().leftCols(modes);
  avatarNeutral_ = modes_.transpose() * (neutralPose - poseMean_);
  return Eigen::MatrixXf(modes_.transpose() * centred);  // modes x m
}

// 3. A by least squares on the first n human components, n from the ACD curve.
core::Result<void> RetargetMap::fitMap(const analysis::PersonModel& person,
                                       const Eigen::MatrixXf& ca,
                                       const RetargetMapOptions& options) {
  const std::vector<int>& db = person.reducedDatabase.frames;
  const Eigen::Index na = person.corpus.rows();
  const int m = databaseSize_;
  const Eigen::VectorXf& ch0 = person.manifold.neutral;
  const Eigen::MatrixXf Y = (ca.colwise() - avatarNeutral_).transpose();  // m x modes
  Eigen::MatrixXf X(m, na);
  for (int j = 0; j < m; ++j) X.row(j) = (person.corpus.col(db[j]) - ch0).transpose();
  int nMax = std::min<int>(static_cast<int>(na), m - 2);
  if (options.maxRegressors > 0) nMax = std::min(nMax, options.maxRegressors);
  acd_ = fitAcdCurve(X, Y, nMax);
  if (acd_.empty())
    return core::fail("retargeting: no regression possible (" + std::to_string(m) +
                      " database faces, " + std::to_string(na) + " appearance parameters)");
  regressors_ = saturatedRegressors(acd_, options);
  A_ = X.leftCols(regressors_).colPivHouseholderQr().solve(Y).transpose();
  humanNeutral_ = ch0;
  x_.resize(regressors_);
  ca_.resize(modes_.cols());
  point_.resize(2);
  return {};
}

// 4. Held-out error over the corpus faces outside the database.
void RetargetMap::measureHeldOut(const analysis::PersonModel& person,
                                 const analysis::AamModel& aam,
                                 const analysis::Shape68& neutralShape,
                                 const Eigen::VectorXf& neutralPose,
                                 LandmarkRetargeter& retargeter) {
  std::vector<char> inDb(static_cast<size_t>(person.corpus.cols()), 0);
  for (int f : person.reducedDatabase.frames) inDb[static_cast<size_t>(f)] = 1;
  std::vector<int> held;
  for (int f = 0; f < person.corpus.cols(); ++f)
    if (!inDb[static_cast<size_t>(f)]) held.push_back(f);
  const size_t stride = std::max<size_t>(1, held.size() / kMaxHeldOutFaces);
  double se = 0, seNeutral = 0;
  int count = 0;
  std::vector<float> predicted(static_cast<size_t>(channels_));
  for (size_t i = 0; i < held.size(); i += stride) {
    const Eigen::VectorXf c = person.corpus.col(held[i]);
    const Eigen::VectorXf truth = solvePose(aam.synthesizeShape(c), neutralShape, retargeter);
    apply(c, predicted);
    for (int k = 0; k < channels_; ++k) {
      se += std::pow(predicted[static_cast<size_t>(k)] - truth(k), 2);
      seNeutral += std::pow(neutralPose(k) - truth(k), 2);
    }
    ++count;
  }
  heldOutFaces_ = count;
  if (count > 0) {
    heldOutRmse_ = std::sqrt(se / (count * channels_));
    heldOutNeutralRmse_ = std::sqrt(seNeutral / (count * channels_));
  }
}

// 5. CMa: the disk -> c_a, through the neutral and the dominant directions' avatar poses.
void RetargetMap::fitCma(const analysis::PersonModel& person, const analysis::AamModel& aam,
                         const analysis::Shape68& neutralShape, LandmarkRetargeter& retargeter) {
  const analysis::SimplexFanData& fan = person.manifold;
  const Eigen::Index nd = fan.directions.cols();
  Eigen::MatrixXf points = Eigen::MatrixXf::Zero(2, nd + 1);
  Eigen::MatrixXf values(modes_.cols(), nd + 1);
  values.col(0) = avatarNeutral_;
  for (Eigen::Index i = 0; i < nd; ++i) {
    points.col(i + 1) = fan.embedding.col(i);
    const Eigen::VectorXf pose = solvePose(aam.synthesizeShape(fan.neutral + fan.directions.col(i)),
                                           neutralShape, retargeter);
    values.col(i + 1) = modes_.transpose() * (pose - poseMean_);
  }
  cma_.emplace(analysis::ThinPlateSpline::fit(points, values, person.controlMap.lambda));
}

void RetargetMap::weightsFromAvatarParams(const Eigen::VectorXf& ca,
                                          std::span<float> weights) const {
  Eigen::Map<Eigen::VectorXf> w(weights.data(), channels_);
  w.noalias() = modes_ * ca;
  w += poseMean_;
  w = w.cwiseMax(0.f).cwiseMin(1.f);
}

void RetargetMap::apply(const Eigen::VectorXf& c, std::span<float> weights) const {
  x_ = c.head(regressors_) - humanNeutral_.head(regressors_);
  ca_.noalias() = A_ * x_;
  ca_ += avatarNeutral_;
  weightsFromAvatarParams(ca_, weights);
}

void RetargetMap::atDisk(float x, float y, std::span<float> weights) const {
  const float r = std::hypot(x, y);
  if (r > 1) x /= r, y /= r;
  point_ << x, y;
  cma_->evaluateInto(point_, ca_);
  weightsFromAvatarParams(ca_, weights);
}

}  // namespace mimic::avatar
