#include "analysis/fitting/face_template_3d.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "analysis/fitting/nonrigid_sfm.h"

namespace mimic::analysis {
namespace {

// The default avatar's 68 iBUG landmark vertices at rest (avatar/model/default_head.cpp), in
// its own frame: metres, +Y up, the face looking along +Z. Copied here because analysis may not
// depend on the avatar module; tests/app/face_template_test.cpp checks the two agree.
constexpr float kDefaultHeadLandmarks[68][3] = {
    {-0.06998f, -0.03783f, 0.01310f},  // 0
    {-0.06686f, -0.04997f, 0.01270f},  // 1
    {-0.06019f, -0.06400f, 0.01532f},  // 2
    {-0.05509f, -0.07280f, 0.01481f},  // 3
    {-0.04640f, -0.08513f, 0.01642f},  // 4
    {-0.04095f, -0.09967f, 0.00962f},  // 5
    {-0.04116f, -0.14555f, 0.00082f},  // 6
    {-0.03581f, -0.19893f, 0.01538f},  // 7
    {0.00462f, -0.19893f, 0.03375f},  // 8
    {0.03585f, -0.19893f, 0.01532f},  // 9
    {0.04118f, -0.14555f, 0.00074f},  // 10
    {0.04097f, -0.09967f, 0.00951f},  // 11
    {0.04642f, -0.08513f, 0.01630f},  // 12
    {0.05512f, -0.07280f, 0.01469f},  // 13
    {0.06022f, -0.06400f, 0.01519f},  // 14
    {0.06688f, -0.04997f, 0.01257f},  // 15
    {0.07001f, -0.03783f, 0.01297f},  // 16
    {-0.05327f, 0.01794f, 0.05360f},  // 17
    {-0.04208f, 0.02136f, 0.06449f},  // 18
    {-0.03278f, 0.02360f, 0.07057f},  // 19
    {-0.02118f, 0.02244f, 0.07578f},  // 20
    {-0.01072f, 0.01903f, 0.07642f},  // 21
    {0.01083f, 0.01903f, 0.07641f},  // 22
    {0.02128f, 0.02244f, 0.07575f},  // 23
    {0.03126f, 0.02360f, 0.07140f},  // 24
    {0.04217f, 0.02136f, 0.06442f},  // 25
    {0.05335f, 0.01794f, 0.05349f},  // 26
    {0.00000f, 0.00178f, 0.07972f},  // 27
    {0.00000f, -0.00965f, 0.08377f},  // 28
    {0.00000f, -0.01989f, 0.09018f},  // 29
    {0.00000f, -0.03067f, 0.10128f},  // 30
    {-0.01404f, -0.03926f, 0.08605f},  // 31
    {-0.00699f, -0.04198f, 0.08018f},  // 32
    {0.00000f, -0.04337f, 0.07805f},  // 33
    {0.00710f, -0.04198f, 0.08019f},  // 34
    {0.01415f, -0.03926f, 0.08601f},  // 35
    {-0.04293f, 0.00050f, 0.06140f},  // 36
    {-0.03514f, 0.00501f, 0.06614f},  // 37
    {-0.02681f, 0.00551f, 0.06583f},  // 38
    {-0.01807f, -0.00000f, 0.06909f},  // 39
    {-0.02681f, -0.00348f, 0.06632f},  // 40
    {-0.03514f, -0.00375f, 0.06658f},  // 41
    {0.01818f, -0.00000f, 0.06905f},  // 42
    {0.02692f, 0.00553f, 0.06583f},  // 43
    {0.03524f, 0.00497f, 0.06612f},  // 44
    {0.04302f, 0.00038f, 0.06119f},  // 45
    {0.03524f, -0.00373f, 0.06656f},  // 46
    {0.02692f, -0.00350f, 0.06633f},  // 47
    {-0.02543f, -0.06400f, 0.06865f},  // 48
    {-0.01741f, -0.05883f, 0.07904f},  // 49
    {-0.00813f, -0.05511f, 0.08220f},  // 50
    {0.00000f, -0.05757f, 0.08364f},  // 51
    {0.00823f, -0.05511f, 0.08216f},  // 52
    {0.01750f, -0.05883f, 0.07897f},  // 53
    {0.02552f, -0.06400f, 0.06856f},  // 54
    {0.01716f, -0.07060f, 0.07582f},  // 55
    {0.00836f, -0.07393f, 0.07728f},  // 56
    {0.00000f, -0.07504f, 0.07753f},  // 57
    {-0.00827f, -0.07393f, 0.07733f},  // 58
    {-0.01707f, -0.07060f, 0.07591f},  // 59
    {-0.02254f, -0.06400f, 0.07135f},  // 60
    {-0.01070f, -0.06400f, 0.07786f},  // 61
    {0.00000f, -0.06400f, 0.07976f},  // 62
    {0.00925f, -0.06400f, 0.07834f},  // 63
    {0.02263f, -0.06400f, 0.07127f},  // 64
    {0.00925f, -0.06400f, 0.07834f},  // 65
    {0.00000f, -0.06400f, 0.07976f},  // 66
    {-0.01070f, -0.06400f, 0.07786f},  // 67
};


// The six-point template of models before issue 10 (mm, x right, y down, z towards the camera;
// the classic values of the OpenCV head-pose tutorials).
struct TemplatePoint {
  int landmark;
  float x, y, z;
};
constexpr TemplatePoint kTemplate[] = {
    {30, 0.f, 0.f, 0.f},          // nose tip
    {8, 0.f, 330.f, -65.f},       // chin
    {36, -225.f, -170.f, -135.f}, // outer corner of the image-left eye
    {45, 225.f, -170.f, -135.f},  // outer corner of the image-right eye
    {48, -150.f, 150.f, -125.f},  // mouth corners
    {54, 150.f, 150.f, -125.f},
};
constexpr int kTemplateSize = static_cast<int>(std::size(kTemplate));

}  // namespace

Eigen::VectorXf genericFaceTemplate3d() {
  Eigen::VectorXf t(3 * kNumLandmarks);
  for (int j = 0; j < kNumLandmarks; ++j) {
    // To the image frame (x right, y down, z away from the camera): F = diag(1, -1, -1).
    t(3 * j) = kDefaultHeadLandmarks[j][0];
    t(3 * j + 1) = -kDefaultHeadLandmarks[j][1];
    t(3 * j + 2) = -kDefaultHeadLandmarks[j][2];
  }
  return t;
}

const ShapeModel3D& genericRigidModel() {
  static const ShapeModel3D kRigid(ShapeModel3DData{normaliseShape3d(genericFaceTemplate3d()),
                                                    Eigen::MatrixXf(3 * kNumLandmarks, 0),
                                                    Eigen::VectorXf(0)});
  return kRigid;
}

HeadPose estimateHeadPose(const Shape68& landmarksPx) {
  ShapeFitScratch scratch;
  return genericRigidModel().fitLandmarks(toShapeVector(landmarksPx), scratch).pose();
}

Eigen::Vector2f legacyYawPitch(const Shape68& lm) {
  Eigen::Matrix<float, kTemplateSize, 3> X;
  Eigen::Matrix<float, kTemplateSize, 2> x;
  for (int i = 0; i < kTemplateSize; ++i) {
    X.row(i) << kTemplate[i].x, kTemplate[i].y, kTemplate[i].z;
    const cv::Point2f p = toPoint2f(lm[kTemplate[i].landmark]);
    x.row(i) << p.x, p.y;
  }
  const Eigen::RowVector3f Xm = X.colwise().mean();
  const Eigen::RowVector2f xm = x.colwise().mean();
  X.rowwise() -= Xm;
  x.rowwise() -= xm;
  // x = X M^T with M 2x3 (scaled-orthographic rows, before orthonormalisation).
  const Eigen::Matrix<float, 3, 2> Mt = X.colPivHouseholderQr().solve(x);
  Eigen::Matrix<float, 2, 3> M = Mt.transpose();
  Eigen::JacobiSVD<Eigen::Matrix<float, 2, 3>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix<float, 2, 3> R =
      svd.matrixU() * Eigen::Matrix<float, 2, 3>::Identity() * svd.matrixV().transpose();
  const Eigen::Vector3f r1 = R.row(0).transpose(), r2 = R.row(1).transpose();
  const Eigen::Vector3f view = r1.cross(r2);  // camera optical axis in template coordinates
  const float z = std::max(std::abs(view.z()), 1e-6f);
  constexpr float kDeg = 180.f / 3.14159265f;
  return {std::atan2(view.x(), z) * kDeg, std::atan2(view.y(), z) * kDeg};
}

}  // namespace mimic::analysis
