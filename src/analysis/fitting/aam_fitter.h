// The 2.5D AAM fitter (thesis 6.2; Sattar et al. 2007): a person's 2D texture model and 3D shape
// model fitted to an image by Gauss-Newton, frame to frame.
//
// Model. The shape is the 3D shape model (shape_model_3d.h) seen through a weak-perspective head
// pose: state q = (scale, rotation, translation, p). The texture is the person's AAM texture
// model (aam_model.h: photometrically normalised grey levels in the reference frame, the mean
// 2D shape drawn `frameScale` wide). A reference pixel x is mapped into the image by the
// piecewise-affine warp W(x; q) from the reference mesh to the projected 3D shape.
//
// Algorithm: project-out inverse compositional (POIC; Matthews & Baker, IJCV 2004, sec. 4.2;
// menpofit's ProjectOutInverseCompositional), extended to the 3D shape model:
//  - precomputed once per level: the steepest-descent images SD_k = grad(A0) . dW/dq_k of the
//    mean texture A0 for every parameter of q (linearised at the frontal reference state whose
//    projection is the reference shape), with the texture modes projected out of them, and
//    D = (SD^T SD)^-1 SD^T;
//  - per iteration: sample the image at W(x; q) (bilinear), normalise it (zero mean, unit
//    variance), e = sample - A0, dq = D e; compose: the reference landmarks moved by the
//    inverse increment, -dW/dq dq, are carried into the image through the current
//    piecewise-affine warp (each landmark by the affine maps of its triangles, averaged: sec.
//    4.1.1 of the paper), and the 3D shape model is fitted to those points
//    (ShapeModel3D::fit, warm-started): the state always stays a valid 3D face seen through a
//    rigid pose (the "2.5D" constraint), never a free 2D mesh;
//  - coarse to fine: `levels` reference resolutions, each level halving the reference frame
//    (texture model resampled with a Gaussian, modes re-orthonormalised), the image sampled from
//    the pyramid level whose pixels match the reference pixels (cv::pyrDown of a region around
//    the face), so sampling never aliases.
// Why POIC: its per-iteration cost is one warp sample plus an n x Npix product (n = 6 + K
// parameters), with nothing recomputed per frame; simultaneous IC costs an (n+Kt)^2 x Npix
// Hessian per iteration. The person-specific texture model makes the project-out
// approximation (appearance variation orthogonal to the warp update) close to exact; the
// measurements that decided it are in the README (tracker section) and bench/bench_fitter.cpp.
// Outputs: the state, its landmarks, the texture parameters b_t of the final sample (full
// texture PCA, for the appearance vector), the residual and per-iteration costs. The residual is
// the RMS of the normalised texture (units of its standard deviation) left after the
// projected-out subspace (the first `projectOutModes` texture modes, offset and gain) is
// removed: the fitter's own cost. Not the full PCA's reconstruction error, because a PCA keeping
// 98 % of the variance of N calibration frames has nearly N modes and reproduces its own
// training frames almost exactly, so a gate set on those would reject every new frame.
//
// Thread safety: an AamFitter is immutable after construction and shared by any number of
// threads; each thread passes its own AamFitScratch. fit() allocates nothing once a scratch has
// seen a face of that size (its image buffers grow only when the face grows).
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "analysis/aam/aam_model.h"
#include "analysis/fitting/shape_model_3d.h"

namespace mimic::analysis {

struct AamFitterOptions {
  int levels = 2;                 // reference resolutions (1 = fine only, at most 4)
  int coarseIterations = 8;       // per coarse level
  int fineIterations = 12;
  float tolerancePx = 0.1f;       // stop a level when no landmark moves more than this (image px)
  int projectOutModes = 24;       // texture modes projected out of the update (most variance)
  int shapeIterations = 3;        // LM iterations of the shape projection per fit iteration
  float noiseFraction = 0.02f;    // prior on p in the projection (ShapeFitOptions)
};

struct AamFitResult {
  static constexpr int kMaxCosts = 64;
  ShapeState state;
  Eigen::VectorXf landmarksPx;    // 136
  Eigen::VectorXf textureParams;  // b_t, Kt values
  float residual = 0;             // final, project-out (see above)
  int iterations = 0;             // over all levels
  bool converged = false;         // the fine level met the tolerance
  std::array<float, kMaxCosts> costs{};  // project-out error per iteration (mean square)
  int numCosts = 0;
};

// Per-stage time of the last fit, for the benchmark's cost split (nanoseconds).
struct AamFitTimings {
  int64_t imageNs = 0, warpNs = 0, updateNs = 0, composeNs = 0, finishNs = 0;
};

struct AamFitScratch {
  cv::Mat roiGrey8;
  std::vector<cv::Mat> pyramid;   // CV_32F, level 0 = region of the frame
  std::vector<cv::Mat> pyramidRows;  // pyrDownInto's horizontal pass, per level
  int pyramidTop = 0;             // highest level prepared
  cv::Rect roi;
  Eigen::VectorXf sample, error, projection, delta, moved, target, points, shape3d;
  std::array<Eigen::VectorXf, 4> levelSample, levelError;  // per level (fit swaps them in)
  std::vector<Eigen::Matrix<float, 2, 3>> affine;  // reference triangle -> image, per triangle
  ShapeFitScratch shapeScratch;
  ShapeState best;                // lowest-cost state of the current level
  AamFitTimings timings;
  bool timing = false;            // fill `timings` (adds clock reads)
};

class AamFitter {
 public:
  // Requires: the AAM's texture model and mesh, and a non-empty shape model.
  AamFitter(const AamModelData& aam, ShapeModel3D shape, const AamFitterOptions& options = {});

  const ShapeModel3D& shapeModel() const { return shape_; }
  const AamFitterOptions& options() const { return options_; }
  int numParameters() const { return 6 + shape_.numModes(); }
  int numTexturePixels(int level = 0) const { return static_cast<int>(levels_[level].pixTri.size()); }

  // Fits the model to the face in `bgr` (CV_8UC3 or CV_8UC1) from `start` (the previous frame's
  // state, or one fitted to detector landmarks). `result` is overwritten (its buffers reused).
  void fit(const cv::Mat& bgr, const ShapeState& start, AamFitScratch& scratch,
           AamFitResult& result) const;

  // The normalised texture of `bgr` under `state` and its residual against the texture model
  // (what fit() reports for its final state). For tests and calibration.
  float residualAt(const cv::Mat& bgr, const ShapeState& state, AamFitScratch& scratch,
                   Eigen::VectorXf* textureParams = nullptr) const;

 private:
  struct Level {
    float refScale = 1;                         // level reference px per fine reference px
    std::vector<std::array<int, 3>> pixTri;     // landmark indices of each pixel's triangle
    std::vector<std::array<float, 3>> pixBary;  // its barycentric coordinates
    Eigen::VectorXf a0;                         // mean texture, normalised
    Eigen::MatrixXf basis;                      // Npix x Kb, orthonormal (projected out)
    Eigen::MatrixXf descent;                    // n x Npix
    Eigen::MatrixXf shapeJacobian;              // 136 x n, level reference px
    Eigen::VectorXf reference;                  // 136, level reference px
    float referenceRadius = 1;                  // RMS point distance of `reference`
    std::vector<Eigen::Matrix2f> refInverse;    // per triangle: inverse of its edge matrix
  };
  Level makeLevel(float refScale, const cv::Mat& meanImage, const std::vector<cv::Mat>& modeImages) const;
  void prepareImage(const cv::Mat& bgr, const Eigen::VectorXf& pointsPx, float radiusPx,
                    AamFitScratch& s) const;
  // Samples level `l` at `pointsPx` from pyramid level `pyr`; returns false when the face is
  // degenerate (flat texture).
  bool sampleLevel(const Level& l, int pyr, const Eigen::VectorXf& pointsPx, AamFitScratch& s) const;
  void compose(const Level& l, const Eigen::VectorXf& pointsPx, AamFitScratch& s) const;
  float projectOutResidual(const Level& l, AamFitScratch& s) const;  // of s.sample
  int pyramidLevelFor(const Level& l, float radiusPx) const;

  AamModelData aam_;
  ShapeModel3D shape_;
  AamFitterOptions options_;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<std::vector<int>> landmarkTriangles_;  // triangles around each landmark
  std::vector<Level> levels_;                        // 0 = fine
  int maxPyramid_ = 4;
};

// cv::pyrDown of a CV_32F image (5-tap binomial [1 4 6 4 1] / 16 in x and y, every other
// sample kept, BORDER_REFLECT_101, output ((w + 1) / 2, (h + 1) / 2)), written out because
// cv::pyrDown allocates its row buffers on every call and the fitter must not allocate per frame.
// `rows` holds the horizontally filtered rows; both buffers are reused while the size holds.
void pyrDownInto(const cv::Mat& src, cv::Mat& rows, cv::Mat& dst);

// The pose-free appearance vector c of a fitted face (issue 10): the shape part from the frontal
// projection of the fitted 3D shape X(p) (no pose), Procrustes-aligned onto the AAM's mean and
// projected on its shape modes; the texture part b_t as fitted (sampled in the reference frame,
// i.e. frontalised by the warp); c from the combined PCA (eq. 3.4-3.6). Requires an AAM whose
// shape model was trained on such frontal shapes (PersonModel::poseFree).
Eigen::VectorXf poseFreeAppearance(const AamModel& aam, const ShapeModel3D& shape,
                                   const Eigen::VectorXf& params,
                                   const Eigen::VectorXf& textureParams);

}  // namespace mimic::analysis
