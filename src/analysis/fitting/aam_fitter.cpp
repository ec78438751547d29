#include "analysis/fitting/aam_fitter.h"

#include "analysis/aam/reference_frame.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace mimic::analysis {
namespace {

constexpr int kP = kNumLandmarks;

int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Bilinear sample of a CV_32FC1 image, coordinates clamped to it.
inline float bilinear(const cv::Mat& img, float x, float y) {
  const float mx = static_cast<float>(img.cols - 1), my = static_cast<float>(img.rows - 1);
  // NaN (a diverged state) samples the corner rather than indexing out of the image.
  x = x >= 0.f ? std::min(x, mx) : 0.f;
  y = y >= 0.f ? std::min(y, my) : 0.f;
  const int x0 = std::min(static_cast<int>(x), std::max(0, img.cols - 2));
  const int y0 = std::min(static_cast<int>(y), std::max(0, img.rows - 2));
  const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
  const float fx = x - x0, fy = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

// The state perturbed along parameter k by eps, in the parameterisation ShapeModel3D::fit
// updates: scale, left-multiplied rotation (3), translation (2), p.
ShapeState perturbed(const ShapeState& s, int k, float eps) {
  ShapeState out = s;
  if (k == 0) out.scale += eps;
  else if (k <= 3) out.rotation = rotationExp(Eigen::Vector3f::Unit(k - 1) * eps) * s.rotation;
  else if (k <= 5) out.translation(k - 4) += eps;
  else out.params(k - 6) += eps;
  return out;
}

}  // namespace

AamFitter::AamFitter(const AamModelData& aam, ShapeModel3D shape, const AamFitterOptions& options)
    : aam_(aam), shape_(std::move(shape)), options_(options), triangles_(aam.triangles) {
  assert(!shape_.empty() && "AamFitter: needs a 3D shape model");
  assert(aam_.shape.mean.size() == 2 * kP && "AamFitter: needs the AAM's mean shape");
  landmarkTriangles_.resize(kP);
  for (int t = 0; t < static_cast<int>(triangles_.size()); ++t)
    for (int v : triangles_[t]) landmarkTriangles_[v].push_back(t);
  const PiecewiseAffineWarp warp(framePixels(aam_, aam_.shape.mean), triangles_, aam_.frameSize);
  assert(warp.numPixels() == aam_.texture.mean.size() && "AamFitter: texture/mesh mismatch");
  const cv::Mat meanImage = warp.toImage(aam_.texture.mean, 0.f, 3);
  const int kb = std::min<int>(options_.projectOutModes, aam_.texture.numModes());
  std::vector<cv::Mat> modeImages;
  for (int k = 0; k < kb; ++k)
    modeImages.push_back(warp.toImage(aam_.texture.modes.col(k), 0.f, 3));
  for (int l = 0; l < std::clamp(options_.levels, 1, 4); ++l)
    levels_.push_back(makeLevel(std::pow(0.5f, static_cast<float>(l)), meanImage, modeImages));
}

AamFitter::Level AamFitter::makeLevel(float refScale, const cv::Mat& meanImage,
                                      const std::vector<cv::Mat>& modeImages) const {
  Level l;
  l.refScale = refScale;
  l.reference = framePixels(aam_, aam_.shape.mean) * refScale;
  l.referenceRadius = rmsRadius(l.reference);
  const cv::Size size(static_cast<int>(std::ceil(aam_.frameSize.width * refScale)) + 1,
                      static_cast<int>(std::ceil(aam_.frameSize.height * refScale)) + 1);
  const PiecewiseAffineWarp warp(l.reference, triangles_, size);
  const int npix = warp.numPixels();
  l.pixTri.resize(npix);
  l.pixBary.resize(npix);
  for (int p = 0; p < npix; ++p) {
    l.pixTri[p] = triangles_[warp.pixelTriangle(p)];
    l.pixBary[p] = warp.pixelBary(p);
  }

  // Texture model at this resolution: the fine images blurred and resampled (fine level: as is).
  const float sigma = refScale < 1 ? 0.5f / refScale : 0.f;
  auto resample = [&](const cv::Mat& fine) {
    cv::Mat src = fine;
    if (sigma > 0) cv::GaussianBlur(fine, src, cv::Size(0, 0), sigma);
    Eigen::VectorXf v(npix);
    for (int p = 0; p < npix; ++p)
      v(p) = bilinear(src, warp.pixelX(p) / refScale, warp.pixelY(p) / refScale);
    return v;
  };
  const int kb = static_cast<int>(modeImages.size());
  // Projected out of the update: the texture modes, and the two directions the photometric
  // normalisation of every sample removes (a constant offset, and a gain, i.e. A0 itself).
  Eigen::MatrixXf modes(npix, kb + 2);
  if (refScale == 1.f) {
    l.a0 = aam_.texture.mean;
    if (kb > 0) modes.rightCols(kb) = aam_.texture.modes.leftCols(kb);
  } else {
    l.a0 = normaliseTexture(resample(meanImage));
    for (int k = 0; k < kb; ++k) modes.col(2 + k) = resample(modeImages[k]);
  }
  modes.col(0).setOnes();
  modes.col(1) = l.a0;
  {
    Eigen::HouseholderQR<Eigen::MatrixXf> qr(modes);
    l.basis = qr.householderQ() * Eigen::MatrixXf::Identity(npix, kb + 2);
  }

  // Gradient of the mean texture (central differences on the border-extended image).
  const cv::Mat a0Image = warp.toImage(l.a0, 0.f, 2);
  Eigen::MatrixXf grad(npix, 2);
  for (int p = 0; p < npix; ++p) {
    const int x = warp.pixelX(p), y = warp.pixelY(p);
    const int xm = std::max(0, x - 1), xp = std::min(a0Image.cols - 1, x + 1);
    const int ym = std::max(0, y - 1), yp = std::min(a0Image.rows - 1, y + 1);
    grad(p, 0) = (a0Image.at<float>(y, xp) - a0Image.at<float>(y, xm)) / std::max(1, xp - xm);
    grad(p, 1) = (a0Image.at<float>(yp, x) - a0Image.at<float>(ym, x)) / std::max(1, yp - ym);
  }

  // dW/dq at the frontal reference state (the state whose projection is the reference shape).
  ShapeState ref = shape_.similarityStart(l.reference);
  ShapeFitScratch scratch;
  shape_.fit(l.reference, ref, scratch);
  const int n = numParameters();
  l.shapeJacobian.resize(2 * kP, n);
  Eigen::VectorXf plus, minus;
  for (int k = 0; k < n; ++k) {
    float eps = 1e-3f;
    if (k == 0) eps = 1e-3f * ref.scale;
    else if (k >= 4 && k <= 5) eps = 1e-2f;
    else if (k >= 6) eps = 1e-3f * std::sqrt(std::max(shape_.data().variances(k - 6), 1e-12f));
    shape_.project(perturbed(ref, k, eps), plus);
    shape_.project(perturbed(ref, k, -eps), minus);
    l.shapeJacobian.col(k) = (plus - minus) / (2 * eps);
  }

  Eigen::MatrixXf sd(npix, n);
  for (int p = 0; p < npix; ++p) {
    const std::array<int, 3>& t = l.pixTri[p];
    const std::array<float, 3>& w = l.pixBary[p];
    for (int k = 0; k < n; ++k) {
      float dx = 0, dy = 0;
      for (int i = 0; i < 3; ++i) {
        dx += w[i] * l.shapeJacobian(2 * t[i], k);
        dy += w[i] * l.shapeJacobian(2 * t[i] + 1, k);
      }
      sd(p, k) = grad(p, 0) * dx + grad(p, 1) * dy;
    }
  }
  if (kb > 0) sd -= l.basis * (l.basis.transpose() * sd);
  Eigen::MatrixXf h = sd.transpose() * sd;
  // Directions the frontal linearisation does not see (depth-only deformation) get no update
  // here; the shape projection after composition resolves them from the landmarks.
  const float ridge = 1e-4f * h.trace() / n;
  h.diagonal().array() += ridge;
  l.descent = h.ldlt().solve(sd.transpose());

  l.refInverse.resize(triangles_.size());
  for (size_t t = 0; t < triangles_.size(); ++t) {
    const auto& tr = triangles_[t];
    Eigen::Matrix2f e;
    e.col(0) = l.reference.segment<2>(2 * tr[1]) - l.reference.segment<2>(2 * tr[0]);
    e.col(1) = l.reference.segment<2>(2 * tr[2]) - l.reference.segment<2>(2 * tr[0]);
    l.refInverse[t] = e.inverse();
  }
  return l;
}

int AamFitter::pyramidLevelFor(const Level& l, float radiusPx) const {
  // The same rule as PiecewiseAffineWarp::sampleAntiAliased (how the texture model was trained).
  return std::min(analysis::pyramidLevelFor(radiusPx / l.referenceRadius), maxPyramid_);
}

void pyrDownInto(const cv::Mat& src, cv::Mat& rows, cv::Mat& dst) {
  const int w = src.cols, h = src.rows, ow = (w + 1) / 2, oh = (h + 1) / 2;
  rows.create(h, ow, CV_32F);
  dst.create(oh, ow, CV_32F);
  auto reflect = [](int i, int n) { return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i); };
  for (int y = 0; y < h; ++y) {
    const float* in = src.ptr<float>(y);
    float* out = rows.ptr<float>(y);
    for (int x = 0; x < ow; ++x) {
      const int c = 2 * x;
      if (c >= 2 && c + 2 < w) {
        out[x] = (in[c - 2] + in[c + 2] + 4.f * (in[c - 1] + in[c + 1]) + 6.f * in[c]) * (1.f / 16);
      } else {
        out[x] = (in[reflect(c - 2, w)] + in[reflect(c + 2, w)] +
                  4.f * (in[reflect(c - 1, w)] + in[reflect(c + 1, w)]) + 6.f * in[c]) *
                 (1.f / 16);
      }
    }
  }
  for (int y = 0; y < oh; ++y) {
    const int c = 2 * y;
    const float* r0 = rows.ptr<float>(reflect(c - 2, h));
    const float* r1 = rows.ptr<float>(reflect(c - 1, h));
    const float* r2 = rows.ptr<float>(c);
    const float* r3 = rows.ptr<float>(reflect(c + 1, h));
    const float* r4 = rows.ptr<float>(reflect(c + 2, h));
    float* out = dst.ptr<float>(y);
    for (int x = 0; x < ow; ++x)
      out[x] = (r0[x] + r4[x] + 4.f * (r1[x] + r3[x]) + 6.f * r2[x]) * (1.f / 16);
  }
}

void AamFitter::prepareImage(const cv::Mat& bgr, const Eigen::VectorXf& pts, float radiusPx,
                             AamFitScratch& s) const {
  float minX = pts(0), maxX = pts(0), minY = pts(1), maxY = pts(1);
  for (int j = 1; j < kP; ++j) {
    minX = std::min(minX, pts(2 * j));
    maxX = std::max(maxX, pts(2 * j));
    minY = std::min(minY, pts(2 * j + 1));
    maxY = std::max(maxY, pts(2 * j + 1));
  }
  // A region with a margin for the motion of one frame, its size quantised and only grown (or
  // shrunk when far too large), so the buffers are reused from frame to frame.
  const float side = 1.8f * std::max(maxX - minX, maxY - minY) + 16.f;
  auto quantise = [](float v) { return 32 * static_cast<int>(std::ceil(v / 32.f)); };
  int w = s.roi.width, h = s.roi.height;
  const int need = quantise(side);
  if (w < need || w > 2 * need) w = h = need;
  w = std::min(w, bgr.cols);
  h = std::min(h, bgr.rows);
  const float cx = 0.5f * (minX + maxX), cy = 0.5f * (minY + maxY);
  const int x = std::clamp(static_cast<int>(std::lround(cx - w / 2.f)), 0, bgr.cols - w);
  const int y = std::clamp(static_cast<int>(std::lround(cy - h / 2.f)), 0, bgr.rows - h);
  s.roi = cv::Rect(x, y, w, h);
  const cv::Mat region = bgr(s.roi);
  if (region.channels() == 3) cv::cvtColor(region, s.roiGrey8, cv::COLOR_BGR2GRAY);
  else if (region.channels() == 4) cv::cvtColor(region, s.roiGrey8, cv::COLOR_BGRA2GRAY);
  else region.copyTo(s.roiGrey8);
  // One level more than the coarsest needs now: the scale may grow during the fit.
  const int top = std::min(maxPyramid_, pyramidLevelFor(levels_.back(), radiusPx) + 1);
  s.pyramidTop = top;
  if (static_cast<int>(s.pyramid.size()) < maxPyramid_ + 1) {
    s.pyramid.resize(maxPyramid_ + 1);
    s.pyramidRows.resize(maxPyramid_ + 1);
  }
  s.roiGrey8.convertTo(s.pyramid[0], CV_32F);
  for (int l = 1; l <= top; ++l) {
    if (s.pyramid[l - 1].cols < 4 || s.pyramid[l - 1].rows < 4) {
      s.pyramid[l] = s.pyramid[l - 1];
      continue;
    }
    pyrDownInto(s.pyramid[l - 1], s.pyramidRows[l], s.pyramid[l]);
  }
}

bool AamFitter::sampleLevel(const Level& l, int pyr, const Eigen::VectorXf& pts,
                            AamFitScratch& s) const {
  pyr = std::min(pyr, s.pyramidTop);
  const cv::Mat& img = s.pyramid[pyr];
  const float inv = 1.f / static_cast<float>(1 << pyr);
  const float ox = static_cast<float>(s.roi.x), oy = static_cast<float>(s.roi.y);
  const int npix = static_cast<int>(l.pixTri.size());
  s.sample.resize(npix);
  double sum = 0, sum2 = 0;
  for (int p = 0; p < npix; ++p) {
    const std::array<int, 3>& t = l.pixTri[p];
    const std::array<float, 3>& w = l.pixBary[p];
    const float x = w[0] * pts(2 * t[0]) + w[1] * pts(2 * t[1]) + w[2] * pts(2 * t[2]);
    const float y = w[0] * pts(2 * t[0] + 1) + w[1] * pts(2 * t[1] + 1) + w[2] * pts(2 * t[2] + 1);
    const float v = bilinear(img, (x - ox) * inv, (y - oy) * inv);
    s.sample(p) = v;
    sum += v;
    sum2 += double(v) * v;
  }
  const double mean = sum / npix;
  const double var = sum2 / npix - mean * mean;
  if (var < 1e-6) return false;
  s.sample = (s.sample.array() - static_cast<float>(mean)) / static_cast<float>(std::sqrt(var));
  return true;
}

void AamFitter::compose(const Level& l, const Eigen::VectorXf& pts, AamFitScratch& s) const {
  s.affine.resize(triangles_.size());
  for (size_t t = 0; t < triangles_.size(); ++t) {
    const auto& tr = triangles_[t];
    Eigen::Matrix2f c;
    c.col(0) = pts.segment<2>(2 * tr[1]) - pts.segment<2>(2 * tr[0]);
    c.col(1) = pts.segment<2>(2 * tr[2]) - pts.segment<2>(2 * tr[0]);
    const Eigen::Matrix2f m = c * l.refInverse[t];
    s.affine[t].leftCols<2>() = m;
    s.affine[t].col(2) = pts.segment<2>(2 * tr[0]) - m * l.reference.segment<2>(2 * tr[0]);
  }
  s.target.resize(2 * kP);
  for (int j = 0; j < kP; ++j) {
    const Eigen::Vector2f r = s.moved.segment<2>(2 * j);
    Eigen::Vector2f acc = Eigen::Vector2f::Zero();
    for (int t : landmarkTriangles_[j]) acc += s.affine[t].leftCols<2>() * r + s.affine[t].col(2);
    s.target.segment<2>(2 * j) = acc / static_cast<float>(landmarkTriangles_[j].size());
  }
}

void AamFitter::fit(const cv::Mat& bgr, const ShapeState& start, AamFitScratch& s,
                    AamFitResult& r) const {
  assert(!bgr.empty() && bgr.depth() == CV_8U);
  const bool timing = s.timing;
  int64_t t0 = timing ? nowNs() : 0;
  if (timing) s.timings = {};
  auto lap = [&](int64_t& slot) {
    if (!timing) return;
    const int64_t t = nowNs();
    slot += t - t0;
    t0 = t;
  };
  r.state = start;
  r.iterations = 0;
  r.numCosts = 0;
  r.converged = false;
  shape_.project(r.state, s.points, s.shape3d);
  prepareImage(bgr, s.points, rmsRadius(s.points), s);
  lap(s.timings.imageNs);

  ShapeFitOptions so;
  so.maxIterations = options_.shapeIterations;
  so.noiseFraction = options_.noiseFraction;
  bool degenerate = false;
  for (int lv = static_cast<int>(levels_.size()) - 1; lv >= 0 && !degenerate; --lv) {
    const Level& l = levels_[lv];
    // Each level keeps its own sample and error buffers (swapped in and out: no reallocation
    // when the pixel count changes between levels).
    std::swap(s.sample, s.levelSample[lv]);
    std::swap(s.error, s.levelError[lv]);
    const int maxIt = lv == 0 ? options_.fineIterations : options_.coarseIterations;
    // Gauss-Newton can overshoot where the linearisation is poor (large turns): the state of the
    // lowest cost is kept, and the level stops when the cost rose twice in a row. (Measured:
    // going back to that state with half the step instead recovered none of the failed fits of
    // RenderedHeadPoseTest and lost accuracy on the synthetic ones.)
    float best = std::numeric_limits<float>::infinity();
    int rises = 0;
    for (int it = 0; it < maxIt; ++it) {
      const int pyr = pyramidLevelFor(l, rmsRadius(s.points));
      if (!sampleLevel(l, pyr, s.points, s)) {
        degenerate = true;
        break;
      }
      s.error = s.sample - l.a0;
      lap(s.timings.warpNs);
      s.projection.noalias() = l.basis.transpose() * s.error;
      const float cost = (s.error.squaredNorm() - s.projection.squaredNorm()) / s.error.size();
      if (r.numCosts < AamFitResult::kMaxCosts) r.costs[r.numCosts++] = cost;
      if (cost < best) {
        best = cost;
        s.best = r.state;
        rises = 0;
      } else if (++rises >= 2) {
        r.state = s.best;
        shape_.project(r.state, s.points, s.shape3d);
        break;
      }
      s.delta.noalias() = l.descent * s.error;
      s.moved = l.reference;
      s.moved.noalias() -= l.shapeJacobian * s.delta;
      lap(s.timings.updateNs);
      compose(l, s.points, s);
      shape_.fit(s.target, r.state, s.shapeScratch, so);
      s.moved = s.points;  // previous landmarks
      shape_.project(r.state, s.points, s.shape3d);
      const float step = (s.points - s.moved).cwiseAbs().maxCoeff();
      lap(s.timings.composeNs);
      ++r.iterations;
      if (step < options_.tolerancePx * static_cast<float>(1 << lv)) {
        if (lv == 0) r.converged = true;
        break;
      }
    }
    std::swap(s.sample, s.levelSample[lv]);
    std::swap(s.error, s.levelError[lv]);
  }
  r.landmarksPx = s.points;
  const Level& fine = levels_[0];
  r.textureParams.resize(aam_.texture.numModes());
  if (degenerate || !sampleLevel(fine, pyramidLevelFor(fine, rmsRadius(s.points)), s.points, s)) {
    r.textureParams.setZero();
    r.residual = std::numeric_limits<float>::infinity();
    r.converged = false;
  } else {
    r.residual = projectOutResidual(fine, s);
    s.error = s.sample - aam_.texture.mean;
    r.textureParams.noalias() = aam_.texture.modes.transpose() * s.error;
  }
  lap(s.timings.finishNs);
}

float AamFitter::projectOutResidual(const Level& l, AamFitScratch& s) const {
  s.error = s.sample - l.a0;
  s.projection.noalias() = l.basis.transpose() * s.error;
  return std::sqrt(std::max(0.f, s.error.squaredNorm() - s.projection.squaredNorm()) /
                   static_cast<float>(s.error.size()));
}

float AamFitter::residualAt(const cv::Mat& bgr, const ShapeState& state, AamFitScratch& s,
                            Eigen::VectorXf* textureParams) const {
  shape_.project(state, s.points, s.shape3d);
  prepareImage(bgr, s.points, rmsRadius(s.points), s);
  const Level& fine = levels_[0];
  if (!sampleLevel(fine, pyramidLevelFor(fine, rmsRadius(s.points)), s.points, s))
    return std::numeric_limits<float>::infinity();
  const float residual = projectOutResidual(fine, s);
  if (textureParams) *textureParams = aam_.texture.modes.transpose() * (s.sample - aam_.texture.mean);
  return residual;
}

Eigen::VectorXf poseFreeAppearance(const AamModel& aam, const ShapeModel3D& shape,
                                   const Eigen::VectorXf& params,
                                   const Eigen::VectorXf& textureParams) {
  const Eigen::VectorXf frontal = shape.frontal(params);
  const Pca& pca = aam.data().shape;
  const Eigen::VectorXf aligned = alignSimilarity(frontal, pca.mean).apply(frontal);
  return aam.appearanceFromParams(pca.project(aligned), textureParams);
}

}  // namespace mimic::analysis
