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

core::Result<RetargetMap> RetargetMap::build(const analysis::PersonModel& person,
                                             const analysis::AamModel& aam,
                                             LandmarkRetargeter& retargeter,
                                             const RetargetMapOptions& options) {
  const std::vector<int>& db = person.reducedDatabase.frames;
  const Eigen::Index na = person.corpus.rows();
  if (db.size() < 3)
    return core::fail("retargeting: the person model's reduced database has " +
                      std::to_string(db.size()) + " faces (at least 3 are needed)");
  if (person.manifold.neutral.size() != na || person.manifold.embedding.rows() != 2)
    return core::fail("retargeting: the person model has no 2D expression manifold");
  for (int f : db)
    if (f < 0 || f >= person.corpus.cols())
      return core::fail("retargeting: reduced database frame " + std::to_string(f) +
                        " is outside the corpus");

  RetargetMap map;
  map.channels_ = retargeter.channelCount();
  const int m = static_cast<int>(db.size());
  map.databaseSize_ = m;
  const Eigen::VectorXf& ch0 = person.manifold.neutral;
  const analysis::Shape68 neutralShape = aam.synthesizeShape(ch0);

  // 1. The avatar's poses of the reduced database.
  map.poses_.resize(map.channels_, m);
  for (int j = 0; j < m; ++j)
    map.poses_.col(j) = solvePose(aam.synthesizeShape(person.corpus.col(db[j])), neutralShape,
                                  retargeter);
  const Eigen::VectorXf neutralPose = solvePose(neutralShape, neutralShape, retargeter);

  // 2. Avatar appearance space: PCA of the poses.
  map.poseMean_ = map.poses_.rowwise().mean();
  const Eigen::MatrixXf centred = map.poses_.colwise() - map.poseMean_;
  Eigen::BDCSVD<Eigen::MatrixXf> svd(centred, Eigen::ComputeThinU);
  const Eigen::VectorXf sv2 = svd.singularValues().array().square();
  const double total = sv2.sum();
  if (total <= 1e-12)
    return core::fail("retargeting: the avatar's poses of the reduced database do not vary "
                      "(its morphs do not move its landmarks like the person's face)");
  int modes = 0;
  for (double acc = 0; modes < std::min<int>(m - 1, static_cast<int>(sv2.size())) &&
                       acc < options.pcaVariance * total;)
    acc += sv2(modes++);
  map.modes_ = svd.matrixU().leftCols(modes);
  const Eigen::MatrixXf ca = map.modes_.transpose() * centred;  // modes x m
  map.avatarNeutral_ = map.modes_.transpose() * (neutralPose - map.poseMean_);

  // 3. A by least squares on the first n human components, n from the ACD curve.
  const Eigen::MatrixXf Y = (ca.colwise() - map.avatarNeutral_).transpose();  // m x modes
  Eigen::MatrixXf X(m, na);
  for (int j = 0; j < m; ++j) X.row(j) = (person.corpus.col(db[j]) - ch0).transpose();
  int nMax = std::min<int>(static_cast<int>(na), m - 2);
  if (options.maxRegressors > 0) nMax = std::min(nMax, options.maxRegressors);
  Eigen::VectorXd totalSS(modes);
  for (int k = 0; k < modes; ++k)
    totalSS(k) = (Y.col(k).array() - Y.col(k).mean()).cast<double>().square().sum();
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
    map.acd_.push_back(std::move(point));
  }
  if (map.acd_.empty())
    return core::fail("retargeting: no regression possible (" + std::to_string(m) +
                      " database faces, " + std::to_string(na) + " appearance parameters)");
  // Saturation: the smallest n that the next acdLookahead regressors improve by less than
  // acdSaturation (Figure 4.3: the curve rises steeply, then flattens; a late bump from
  // regressors close to the sample count is overfitting, not a better model).
  map.regressors_ = map.acd_.back().regressors;
  for (size_t i = 0; i < map.acd_.size(); ++i) {
    double gain = -1e300;
    for (size_t j = i + 1; j < map.acd_.size() && j <= i + options.acdLookahead; ++j)
      gain = std::max(gain, map.acd_[j].meanAcd - map.acd_[i].meanAcd);
    if (gain < options.acdSaturation) {
      map.regressors_ = map.acd_[i].regressors;
      break;
    }
  }
  map.A_ = X.leftCols(map.regressors_).colPivHouseholderQr().solve(Y).transpose();
  map.humanNeutral_ = ch0;
  map.x_.resize(map.regressors_);
  map.ca_.resize(modes);
  map.point_.resize(2);

  // 4. Held-out error over the corpus faces outside the database.
  std::vector<char> inDb(static_cast<size_t>(person.corpus.cols()), 0);
  for (int f : db) inDb[static_cast<size_t>(f)] = 1;
  std::vector<int> held;
  for (int f = 0; f < person.corpus.cols(); ++f)
    if (!inDb[static_cast<size_t>(f)]) held.push_back(f);
  const size_t stride = std::max<size_t>(1, held.size() / kMaxHeldOutFaces);
  double se = 0, seNeutral = 0;
  int count = 0;
  std::vector<float> predicted(static_cast<size_t>(map.channels_));
  for (size_t i = 0; i < held.size(); i += stride) {
    const Eigen::VectorXf c = person.corpus.col(held[i]);
    const Eigen::VectorXf truth = solvePose(aam.synthesizeShape(c), neutralShape, retargeter);
    map.apply(c, predicted);
    for (int k = 0; k < map.channels_; ++k) {
      se += std::pow(predicted[static_cast<size_t>(k)] - truth(k), 2);
      seNeutral += std::pow(neutralPose(k) - truth(k), 2);
    }
    ++count;
  }
  map.heldOutFaces_ = count;
  if (count > 0) {
    map.heldOutRmse_ = std::sqrt(se / (count * map.channels_));
    map.heldOutNeutralRmse_ = std::sqrt(seNeutral / (count * map.channels_));
  }

  // 5. CMa: the disk -> c_a, through the neutral and the dominant directions' avatar poses.
  const analysis::SimplexFanData& fan = person.manifold;
  const Eigen::Index nd = fan.directions.cols();
  Eigen::MatrixXf points = Eigen::MatrixXf::Zero(2, nd + 1);
  Eigen::MatrixXf values(modes, nd + 1);
  values.col(0) = map.avatarNeutral_;
  for (Eigen::Index i = 0; i < nd; ++i) {
    points.col(i + 1) = fan.embedding.col(i);
    const Eigen::VectorXf pose =
        solvePose(aam.synthesizeShape(fan.neutral + fan.directions.col(i)), neutralShape, retargeter);
    values.col(i + 1) = map.modes_.transpose() * (pose - map.poseMean_);
  }
  map.cma_.emplace(analysis::ThinPlateSpline::fit(points, values, person.controlMap.lambda));
  return map;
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
