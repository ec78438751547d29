// Synthetic ground truth for the AAM (thesis 3.1.1): faces rendered from a known mean shape,
// known shape modes and known texture modes, under random similarity poses, must give back
// those subspaces and coefficients.
#include "analysis/aam/aam_model.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <opencv2/imgproc.hpp>
#include <iostream>

#include "analysis/aam/synthetic_face.h"

namespace mimic::analysis {
namespace {

constexpr int kShapeModes = 3;
constexpr int kTextureModes = 3;
constexpr float kSourceScale = 2.f;  // texture source image: 2 px per template unit
const cv::Point2f kSourceOffset{100.f, 140.f};

// Orthonormal basis of the columns of m.
Eigen::MatrixXd orth(const Eigen::MatrixXd& m) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(m);
  return qr.householderQ() * Eigen::MatrixXd::Identity(m.rows(), m.cols());
}

// Largest principal angle (degrees) between the column spans of a and b.
double maxPrincipalAngleDeg(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(orth(a).transpose() * orth(b));
  const double smallest = std::clamp(svd.singularValues().minCoeff(), -1.0, 1.0);
  return std::acos(smallest) * 180.0 / M_PI;
}

struct Planted {
  Eigen::VectorXf meanShape;    // template units, centred
  Eigen::MatrixXf shapeModes;   // 136 x 3, orthonormal, orthogonal to similarity motions
  Eigen::VectorXf shapeStd{{6.f, 4.f, 3.f}};
  Eigen::VectorXf textureStd{{12.f, 8.f, 6.f}};
  Triangles triangles;

  static float meanTexture(float u, float v) {
    return 120.f + 40.f * std::cos(u / 14.f) * std::cos(v / 19.f) + 0.4f * v;
  }
  static float textureMode(int k, float u, float v) {
    switch (k) {
      case 0: return std::exp(-((u + 20) * (u + 20) + (v + 10) * (v + 10)) / 120.f) -
                     std::exp(-((u - 20) * (u - 20) + (v + 10) * (v + 10)) / 120.f);
      case 1: return std::sin(u / 9.f) * std::exp(-v * v / 2000.f);
      default: return std::cos(v / 7.f + 0.5f) * std::exp(-u * u / 1500.f);
    }
  }

  Planted() {
    meanShape = toShapeVector(syntheticFrontalFace());
    // Hand-made deformations: mouth opening, brow raise, smile.
    Eigen::MatrixXf raw = Eigen::MatrixXf::Zero(2 * kNumLandmarks, kShapeModes);
    for (int i : {5, 6, 7, 8, 9, 10, 11, 55, 56, 57, 58, 59, 65, 66, 67}) raw(2 * i + 1, 0) = 1.f;
    for (int i = 17; i <= 26; ++i) raw(2 * i + 1, 1) = -1.f;
    raw(2 * 48, 2) = -1.f, raw(2 * 48 + 1, 2) = -1.f, raw(2 * 54, 2) = 1.f,
                raw(2 * 54 + 1, 2) = -1.f;
    raw(2 * 60, 2) = -0.7f, raw(2 * 64, 2) = 0.7f, raw(2 * 49 + 1, 2) = -0.4f,
                raw(2 * 53 + 1, 2) = -0.4f;
    // Remove similarity motions of the mean (translation, rotation, scale): Procrustes
    // would absorb them.
    Eigen::MatrixXd basis(2 * kNumLandmarks, 4 + kShapeModes);
    for (int i = 0; i < kNumLandmarks; ++i) {
      const double x = meanShape(2 * i), y = meanShape(2 * i + 1);
      basis.row(2 * i).head(4) << 1, 0, -y, x;
      basis.row(2 * i + 1).head(4) << 0, 1, x, y;
    }
    basis.rightCols(kShapeModes) = raw.cast<double>();
    shapeModes = orth(basis).rightCols(kShapeModes).cast<float>();
    triangles = delaunayTriangles(meanShape);
  }

  // Texture defined on the mean shape: a source image in which the mean shape is drawn.
  cv::Mat sourceTexture(const Eigen::VectorXf& bt) const {
    cv::Mat img(280, 200, CV_32FC1);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const float u = (x - kSourceOffset.x) / kSourceScale, v = (y - kSourceOffset.y) / kSourceScale;
        float value = meanTexture(u, v);
        for (int k = 0; k < bt.size(); ++k) value += bt(k) * textureMode(k, u, v);
        img.at<float>(y, x) = value;
      }
    return img;
  }
  Eigen::VectorXf sourceShape() const {
    Eigen::VectorXf s = meanShape * kSourceScale;
    for (int i = 0; i < kNumLandmarks; ++i) {
      s(2 * i) += kSourceOffset.x;
      s(2 * i + 1) += kSourceOffset.y;
    }
    return s;
  }
};

struct Rendered {
  AamSample sample;
  Eigen::VectorXf coefficients;  // planted [b_s; b_t]
};

Rendered render(const Planted& p, std::mt19937& rng) {
  std::normal_distribution<float> n01(0.f, 1.f);
  std::uniform_real_distribution<float> uni(-1.f, 1.f);
  Rendered r;
  r.coefficients.resize(kShapeModes + kTextureModes);
  for (int k = 0; k < kShapeModes; ++k) r.coefficients(k) = p.shapeStd(k) * n01(rng);
  for (int k = 0; k < kTextureModes; ++k) r.coefficients(kShapeModes + k) = p.textureStd(k) * n01(rng) / 40.f;
  const Eigen::VectorXf shape = p.meanShape + p.shapeModes * r.coefficients.head(kShapeModes);
  Similarity2D pose;
  const float scale = 1.1f + 0.2f * uni(rng), angle = 0.15f * uni(rng);
  pose.a = scale * std::cos(angle);
  pose.b = scale * std::sin(angle);
  pose.tx = 110.f + 8.f * uni(rng);
  pose.ty = 110.f + 8.f * uni(rng);
  const Eigen::VectorXf shapePx = pose.apply(shape);
  // Texture coefficients are planted in units of 40 grey levels (textureStd / 40).
  const cv::Mat source = p.sourceTexture(r.coefficients.tail(kTextureModes) * 40.f);
  cv::Mat img32 =
      warpImageToShape(source, p.sourceShape(), p.triangles, shapePx, {220, 230}, -1.f);
  // Continue the texture outside the face (the source under the pose) so that bilinear
  // samples on the face border do not mix in an unrelated background.
  const Similarity2D full = alignSimilarity(p.sourceShape(), shapePx);
  const cv::Matx23f m(full.a, -full.b, full.tx, full.b, full.a, full.ty);
  cv::Mat around;
  cv::warpAffine(source, around, m, img32.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  around.copyTo(img32, img32 < 0.f);
  img32.convertTo(r.sample.image, CV_8UC1);
  r.sample.landmarksPx = toShape68(shapePx);
  return r;
}

class AamSyntheticTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    planted_ = new Planted();
    std::mt19937 rng(7);
    std::vector<AamSample> samples;
    for (int i = 0; i < 80; ++i) {
      train_.push_back(render(*planted_, rng));
      samples.push_back(train_.back().sample);
    }
    for (int i = 0; i < 20; ++i) test_.push_back(render(*planted_, rng));
    AamOptions options;
    options.shapeVarianceFraction = 0.98f;
    options.textureVarianceFraction = 0.95f;
    options.appearanceVarianceFraction = 0.98f;
    model_ = new AamModel(buildAam(samples, options));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete planted_;
    train_.clear();
    test_.clear();
  }
  static inline Planted* planted_ = nullptr;
  static inline AamModel* model_ = nullptr;
  static inline std::vector<Rendered> train_, test_;
};

TEST_F(AamSyntheticTest, RecoversPlantedShapeSubspace) {
  ASSERT_EQ(model_->numShapeModes(), kShapeModes);
  // Map the planted modes into the model's normalised frame (rotation and scale only).
  Similarity2D toModel = alignSimilarity(planted_->meanShape, model_->data().shape.mean);
  toModel.tx = toModel.ty = 0.f;
  Eigen::MatrixXd plantedInModel(2 * kNumLandmarks, kShapeModes);
  for (int k = 0; k < kShapeModes; ++k)
    plantedInModel.col(k) = toModel.apply(planted_->shapeModes.col(k)).cast<double>();
  EXPECT_LT(maxPrincipalAngleDeg(plantedInModel, model_->data().shape.modes.cast<double>()), 3.0);
}

TEST_F(AamSyntheticTest, RecoversPlantedTextureSubspace) {
  ASSERT_EQ(model_->numTextureModes(), kTextureModes);
  const PiecewiseAffineWarp& warp = model_->warp();
  auto inFrame = [&](const cv::Mat& source) {
    const cv::Mat f = warpImageToShape(source, planted_->sourceShape(), planted_->triangles,
                                       warp.referenceShape(), warp.size(), 0.f);
    return warp.sample(f, warp.referenceShape()).cast<double>().eval();
  };
  Eigen::VectorXd mean = inFrame(planted_->sourceTexture(Eigen::VectorXf::Zero(0)));
  mean.array() -= mean.mean();
  mean.normalize();
  // To first order, photometric normalisation removes the constant and the mean texture's
  // direction from each planted mode.
  Eigen::MatrixXd planted(warp.numPixels(), kTextureModes);
  for (int k = 0; k < kTextureModes; ++k) {
    Eigen::VectorXf unit = Eigen::VectorXf::Zero(kTextureModes);
    unit(k) = 1.f;
    Eigen::VectorXd m = inFrame(planted_->sourceTexture(unit)) -
                        inFrame(planted_->sourceTexture(Eigen::VectorXf::Zero(kTextureModes)));
    m.array() -= m.mean();
    m -= mean * mean.dot(m);
    planted.col(k) = m;
  }
  EXPECT_LT(maxPrincipalAngleDeg(planted, model_->data().texture.modes.cast<double>()), 5.0);
}

TEST_F(AamSyntheticTest, CombinedModelKeepsAllPlantedModes) {
  EXPECT_EQ(model_->numAppearanceModes(), kShapeModes + kTextureModes);
  EXPECT_GT(model_->data().shapeWeight, 0.f);
  const float r2 = model_->data().texture.variances.sum() / model_->data().shape.variances.sum();
  EXPECT_NEAR(model_->data().shapeWeight * model_->data().shapeWeight, r2, 1e-3f * r2);
}

TEST_F(AamSyntheticTest, ProjectRecoversPlantedCoefficientsUpToALinearMap) {
  // Fit planted = A [c; 1] on the training images, then check it on unseen images.
  const int na = model_->numAppearanceModes();
  const int m = static_cast<int>(train_.size());
  Eigen::MatrixXd x(m, na + 1), y(m, kShapeModes + kTextureModes);
  for (int i = 0; i < m; ++i) {
    x.row(i).head(na) = model_->project(train_[i].sample.image, train_[i].sample.landmarksPx)
                            .cast<double>().transpose();
    x(i, na) = 1.0;
    y.row(i) = train_[i].coefficients.cast<double>().transpose();
  }
  const Eigen::MatrixXd a = x.colPivHouseholderQr().solve(y);
  Eigen::MatrixXd residual(test_.size(), y.cols()), truth(test_.size(), y.cols());
  for (size_t i = 0; i < test_.size(); ++i) {
    Eigen::RowVectorXd xi(na + 1);
    xi.head(na) = model_->project(test_[i].sample.image, test_[i].sample.landmarksPx)
                      .cast<double>().transpose();
    xi(na) = 1.0;
    truth.row(i) = test_[i].coefficients.cast<double>().transpose();
    residual.row(i) = xi * a - truth.row(i);
  }
  for (int k = 0; k < y.cols(); ++k) {
    const double var = (truth.col(k).array() - truth.col(k).mean()).square().mean();
    const double r2 = 1.0 - residual.col(k).squaredNorm() / test_.size() / var;
    EXPECT_GT(r2, 0.97) << "planted coefficient " << k;
  }
}

TEST_F(AamSyntheticTest, RenderedFaceProjectsBackToItsAppearance) {
  const Eigen::VectorXf c =
      model_->project(train_[3].sample.image, train_[3].sample.landmarksPx);
  const cv::Size size(180, 200);
  const cv::Mat face = model_->renderFace(c, size);
  ASSERT_EQ(face.size(), size);
  ASSERT_EQ(face.type(), CV_8UC1);
  EXPECT_EQ(face.at<uint8_t>(0, 0), 0);  // outside the face
  const Eigen::VectorXf back = model_->project(face, model_->renderedShape(c, size));
  // The rendered face is black around it, so border pixels mix in black: a few per cent.
  EXPECT_LT((back - c).norm() / c.norm(), 0.05f)
      << "c = " << c.transpose() << "\nback = " << back.transpose();
}

TEST_F(AamSyntheticTest, SynthesisedShapeMatchesTheAlignedAnnotation) {
  const AamSample& s = train_[5].sample;
  const AamProjection pr = model_->projectParts(s.image, s.landmarksPx);
  const Eigen::VectorXf synth = model_->synthesizeShapeVector(pr.appearance);
  const Eigen::VectorXf aligned = pr.pose.inverse().apply(toShapeVector(s.landmarksPx));
  const float rmsFramePx = (synth - aligned).norm() / std::sqrt(float(kNumLandmarks)) *
                           model_->data().frameScale;
  EXPECT_LT(rmsFramePx, 0.3f);
}

TEST(Pca, SnapshotAndDirectMethodsAgree) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n01;
  Eigen::MatrixXf wide(40, 12), tall;
  for (int i = 0; i < wide.rows(); ++i)
    for (int j = 0; j < wide.cols(); ++j) wide(i, j) = n01(rng) * (1.f + (i % 5));
  const Pca snap = computePca(wide, 1.f);  // 12 samples < 40 dims: Gram matrix
  const Pca direct = computePca(wide.leftCols(12).replicate(1, 4), 1.f);  // 48 samples
  ASSERT_EQ(snap.numModes(), 11);  // centred: rank N-1
  ASSERT_EQ(direct.numModes(), 11);
  for (int k = 0; k < 11; ++k) {
    EXPECT_NEAR(std::abs(snap.modes.col(k).dot(direct.modes.col(k))), 1.f, 1e-3f);
    EXPECT_NEAR(snap.variances(k) * 11.f, direct.variances(k) * 47.f / 4.f, 1e-3f * snap.variances(k) * 11.f);
  }
}

}  // namespace
}  // namespace mimic::analysis
