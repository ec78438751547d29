// Active Appearance Model of one person's face: shape, texture and combined PCA.
//
// Thesis 3.1.1 (eq. 3.1-3.6), after Cootes et al. 1998: shapes are Procrustes-aligned and
// modelled by PCA (s = s_mean + Phi_s b_s); textures are grey levels sampled inside the mean
// shape by a piecewise-affine warp, photometrically normalised to zero mean and unit variance
// and modelled by PCA (t = t_mean + Phi_t b_t); a third PCA on [r * b_s; b_t] gives the
// appearance vector c (b = b_mean + Phi c). r^2 = (sum of kept texture variances) / (sum of
// kept shape variances), so shape and texture contribute comparable variance (W_s = r I).
//
// The trainer is the free function buildAam(); the model (AamModel) is immutable, and every
// method is const and safe to call from many threads at once. AamModelData holds everything a
// model file must store (plain Eigen matrices and vectors); AamModel rebuilds its per-pixel
// look-up tables from it.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "analysis/aam/pca.h"
#include "analysis/aam/piecewise_affine_warp.h"
#include "analysis/aam/shape_alignment.h"

namespace mimic::analysis {

// One annotated training image: BGR or grey (8U or 32F) and its 68 landmarks in pixels (where
// the texture is sampled). `shape`, when given (136 interleaved values, any similarity frame),
// is what the shape PCA models instead of the landmarks: the 2.5D model gives the frontal
// projection of the fitted 3D shape, so the shape modes carry no head pose (issue 10).
struct AamSample {
  cv::Mat image;
  Shape68 landmarksPx = zeroShape68();
  Eigen::VectorXf shape;
};

struct AamOptions {
  float shapeVarianceFraction = 0.98f;       // variance kept by the shape PCA
  float textureVarianceFraction = 0.98f;     // ... by the texture PCA
  float appearanceVarianceFraction = 0.98f;  // ... by the combined PCA: gives N_a
  // Width of the mean shape in the texture reference frame: the fitter's resolution. Measured
  // with `mimic eval-tracker` (README, tracker figures): 96 instead of 64 cut the fitter's
  // jitter on pexels_langer_sad_to_joy.mp4 from 0.63 to 0.46 of dlib's, at 1.3x the time per
  // frame; 128 gave 0.41 at 1.6x.
  int referenceWidthPx = 96;
  int maxModes = 0;           // cap per PCA (0: none)
};

// Serialisable content of an AAM. Shapes live in the normalised Procrustes frame (mean shape
// centred, unit norm); the texture reference frame is that frame scaled by `frameScale` and
// shifted by `frameOffset` into an image of `frameSize` pixels.
struct AamModelData {
  Pca shape;       // 136-dim aligned shapes (x0, y0, x1, y1, ...)
  Pca texture;     // photometrically normalised grey levels of the reference-frame pixels
  Pca appearance;  // on [shapeWeight * b_s; b_t]; the kept modes number N_a
  float shapeWeight = 1.f;  // r
  Triangles triangles;      // fixed mesh on the 68 landmarks (Delaunay on the mean shape)
  cv::Size frameSize;
  float frameScale = 1.f;
  cv::Point2f frameOffset;
  // Average grey-level mean and standard deviation of the training textures before
  // normalisation; used only to turn a synthesised texture back into a viewable image.
  float intensityMean = 128.f, intensityStd = 40.f;
  int numTrainingSamples = 0;
};

// A face image reduced to the model's parameters.
struct AamProjection {
  Eigen::VectorXf shapeParams;    // b_s
  Eigen::VectorXf textureParams;  // b_t
  Eigen::VectorXf appearance;     // c
  Similarity2D pose;              // maps the normalised shape frame to image pixels
};

class AamModel {
 public:
  explicit AamModel(AamModelData data);

  const AamModelData& data() const { return data_; }
  int numAppearanceModes() const { return data_.appearance.numModes(); }  // N_a
  int numShapeModes() const { return data_.shape.numModes(); }
  int numTextureModes() const { return data_.texture.numModes(); }
  int numTexturePixels() const { return warp_.numPixels(); }
  const PiecewiseAffineWarp& warp() const { return warp_; }

  // Appearance vector c of a face in `image` (8U/32F, grey or BGR) annotated by `landmarksPx`
  // (eq. 3.4-3.6). Landmarks may lie partly outside the image (samples are clamped).
  Eigen::VectorXf project(const cv::Mat& image, const Shape68& landmarksPx) const;
  AamProjection projectParts(const cv::Mat& image, const Shape68& landmarksPx) const;

  // c <-> (b_s, b_t) through the combined PCA.
  Eigen::VectorXf appearanceFromParams(const Eigen::VectorXf& shapeParams,
                                       const Eigen::VectorXf& textureParams) const;
  void paramsFromAppearance(const Eigen::VectorXf& c, Eigen::VectorXf& shapeParams,
                            Eigen::VectorXf& textureParams) const;

  // Shape of appearance c in the normalised frame (interleaved, 136 values).
  Eigen::VectorXf synthesizeShapeVector(const Eigen::VectorXf& c) const;
  // Shape of appearance c in texture reference-frame pixels (the frame renderFace starts from).
  Shape68 synthesizeShape(const Eigen::VectorXf& c) const;
  // Normalised texture (zero mean, unit variance) of appearance c, one value per frame pixel.
  Eigen::VectorXf synthesizeTexture(const Eigen::VectorXf& c) const;
  // The face of appearance c as a CV_8UC1 image of `size`: the texture (denormalised with the
  // training averages) warped onto the synthesised shape, centred and scaled to fit; black
  // outside the face.
  cv::Mat renderFace(const Eigen::VectorXf& c, cv::Size size) const;
  // Where renderFace(c, size) puts the 68 landmarks, in pixels of that image.
  Shape68 renderedShape(const Eigen::VectorXf& c, cv::Size size) const;

  // Interleaved normalised shape -> reference-frame pixels.
  Eigen::VectorXf toFramePixels(const Eigen::VectorXf& normalisedShape) const;

 private:
  AamModelData data_;
  PiecewiseAffineWarp warp_;
};

// Trains an AAM (thesis 3.1.1). Requires at least 3 samples with non-empty images.
AamModel buildAam(const std::vector<AamSample>& samples, const AamOptions& options = {});

// Photometric normalisation (Cootes): (g - mean(g)) / std(g); a flat texture keeps std = 1.
// Reports the mean and standard deviation it removed.
Eigen::VectorXf normaliseTexture(const Eigen::VectorXf& grey, float* mean = nullptr,
                                 float* stddev = nullptr);

}  // namespace mimic::analysis
