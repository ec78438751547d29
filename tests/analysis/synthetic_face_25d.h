// A synthetic person for the 2.5D tests, with exact ground truth: a known 3D shape model (the
// generic template with its depth changed and three known deformation modes) and a known
// frontal texture (a smooth skin pattern with dark features at the landmarks, plus one shading
// mode). render() draws the face of any state into an image by the model's own generative
// process: the frontal texture warped piecewise-affinely onto the projected 3D shape, over a
// textured background.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>  // determinant()
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "analysis/aam/aam_model.h"
#include "analysis/fitting/face_template_3d.h"
#include "analysis/fitting/nonrigid_sfm.h"
#include "analysis/fitting/shape_model_3d.h"

namespace mimic::analysis::testing {

struct SyntheticFace25D {
  ShapeModel3D truth;          // the generating 3D model
  cv::Mat texture, shading;    // CV_32FC1 frontal textures (texture + a * shading)
  Eigen::VectorXf textureShape;  // where the mean's frontal projection lies in `texture`
  cv::Mat background;          // CV_32FC1, fixed

  static SyntheticFace25D make(cv::Size imageSize = {320, 280}) {
    SyntheticFace25D f;
    constexpr int kP = kNumLandmarks;
    // Depth 1.3x the template's and a per-point perturbation: the prior is not the truth.
    Eigen::VectorXf mean = normaliseShape3d(genericFaceTemplate3d());
    std::mt19937 rng(11);
    std::normal_distribution<float> n01(0.f, 1.f);
    for (int j = 0; j < kP; ++j) mean(3 * j + 2) = 1.3f * mean(3 * j + 2) + 0.05f * n01(rng);
    mean = normaliseShape3d(mean);
    // In the gauge the 3D model builder uses (yaw = pitch = roll = 0: rotated onto the template
    // by Kabsch), so recovered poses compare with these directly.
    {
      const Eigen::VectorXf templ = normaliseShape3d(genericFaceTemplate3d());
      Eigen::Matrix3f h = Eigen::Matrix3f::Zero();
      for (int j = 0; j < kP; ++j) h += mean.segment<3>(3 * j) * templ.segment<3>(3 * j).transpose();
      Eigen::JacobiSVD<Eigen::Matrix3f> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3f d = Eigen::Matrix3f::Identity();
      if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1;
      const Eigen::Matrix3f q = svd.matrixV() * d * svd.matrixU().transpose();
      for (int j = 0; j < kP; ++j) mean.segment<3>(3 * j) = q * mean.segment<3>(3 * j);
    }
    // Three modes: jaw drop (mouth and chin down and back), smile (corners out and up, forward),
    // brow raise (up).
    Eigen::MatrixXf modes = Eigen::MatrixXf::Zero(3 * kP, 3);
    for (int j = 5; j <= 11; ++j) modes.block<3, 1>(3 * j, 0) << 0, 0.25f, 0.08f;
    for (int j : {56, 57, 58, 65, 66, 67}) modes.block<3, 1>(3 * j, 0) << 0, 0.2f, 0.05f;
    for (int j : {48, 60}) modes.block<3, 1>(3 * j, 1) << -0.15f, -0.1f, -0.05f;
    for (int j : {54, 64}) modes.block<3, 1>(3 * j, 1) << 0.15f, -0.1f, -0.05f;
    for (int j = 17; j <= 26; ++j) modes.block<3, 1>(3 * j, 2) << 0, -0.18f, 0;
    for (int k = 0; k < 3; ++k) modes.col(k).normalize();
    Eigen::HouseholderQR<Eigen::MatrixXf> qr(modes);
    modes = qr.householderQ() * Eigen::MatrixXf::Identity(3 * kP, 3);
    f.truth = ShapeModel3D(ShapeModel3DData{mean, modes, Eigen::Vector3f(0.04f, 0.02f, 0.01f)});

    // Frontal texture: 240 px wide around the mean's frontal projection.
    const Eigen::VectorXf fr = f.truth.frontal(Eigen::VectorXf::Zero(3));
    const float s = 240.f / (fr.reshaped(2, kP).row(0).maxCoeff() - fr.reshaped(2, kP).row(0).minCoeff());
    f.textureShape.resize(2 * kP);
    for (int j = 0; j < kP; ++j)
      f.textureShape.segment<2>(2 * j) = s * fr.segment<2>(2 * j) + Eigen::Vector2f(150.f, 170.f);
    f.texture = cv::Mat(340, 300, CV_32FC1);
    f.shading = cv::Mat(340, 300, CV_32FC1);
    for (int y = 0; y < f.texture.rows; ++y)
      for (int x = 0; x < f.texture.cols; ++x) {
        f.texture.at<float>(y, x) = 150.f + 18.f * std::sin(x / 11.f) * std::cos(y / 17.f);
        f.shading.at<float>(y, x) = 25.f * (x - 150.f) / 150.f;
      }
    auto blob = [&](int from, int to, float radius, float depth) {
      Eigen::Vector2f c = Eigen::Vector2f::Zero();
      for (int j = from; j <= to; ++j) c += f.textureShape.segment<2>(2 * j);
      c /= static_cast<float>(to - from + 1);
      cv::Mat mask = cv::Mat::zeros(f.texture.size(), CV_32FC1);
      cv::circle(mask, cv::Point(cvRound(c.x()), cvRound(c.y())), cvRound(radius), 1.0, -1);
      cv::GaussianBlur(mask, mask, cv::Size(0, 0), radius * 0.4);
      f.texture -= depth * mask;
    };
    blob(36, 41, 14, 90);  // eyes
    blob(42, 47, 14, 90);
    blob(17, 21, 10, 50);  // brows
    blob(22, 26, 10, 50);
    blob(31, 35, 7, 60);   // nostrils
    blob(60, 67, 16, 70);  // mouth
    for (int j = 0; j < kP; ++j) {  // small marks at every landmark: texture everywhere
      const Eigen::Vector2f c = f.textureShape.segment<2>(2 * j);
      cv::circle(f.texture, cv::Point(cvRound(c.x()), cvRound(c.y())), 3, cv::Scalar(110), -1);
    }
    cv::GaussianBlur(f.texture, f.texture, cv::Size(0, 0), 1.5);
    f.background = cv::Mat(imageSize, CV_32FC1);
    for (int y = 0; y < imageSize.height; ++y)
      for (int x = 0; x < imageSize.width; ++x)
        f.background.at<float>(y, x) = 90.f + 40.f * std::sin(x / 23.f + y / 31.f);
    return f;
  }

  // The face of `state` with shading amount `a` (around [-1, 1]), as an 8-bit BGR image.
  // Triangles are drawn nearest first (warpImageToShape keeps the first triangle that covers a
  // pixel), so a turned face hides what is behind its nose as a real one does.
  cv::Mat render(const ShapeState& state, float a, const Triangles& triangles) const {
    Eigen::VectorXf target, x;
    truth.project(state, target);
    truth.shape3d(state.params, x);
    std::vector<std::pair<float, std::array<int, 3>>> byDepth;
    for (const auto& t : triangles) {
      float z = 0;
      for (int v : t) z += (state.rotation * x.segment<3>(3 * v)).z();
      byDepth.push_back({z, t});
    }
    std::sort(byDepth.begin(), byDepth.end(),
              [](const auto& p, const auto& q) { return p.first < q.first; });
    Triangles sorted;
    for (const auto& [z, t] : byDepth) sorted.push_back(t);
    const cv::Mat tex = texture + a * shading;
    cv::Mat face = warpImageToShape(tex, textureShape, sorted, target, background.size(), -1.f);
    cv::Mat out = background.clone();
    face.copyTo(out, face >= 0.f);
    cv::Mat u8, bgr;
    out.convertTo(u8, CV_8UC1);
    cv::cvtColor(u8, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }

  Triangles triangles() const { return delaunayTriangles(textureShape); }

  // A random state: yaw/pitch within the given bounds (degrees), roll +-10, face RMS radius
  // 45-60 px near the image centre, p within +-1.5 standard deviations (the jaw drop >= 0).
  ShapeState randomState(std::mt19937& rng, float maxYaw, float maxPitch) const {
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    ShapeState s;
    s.rotation = rotationFromAngles(maxYaw * u(rng), maxPitch * u(rng), 10.f * u(rng));
    s.scale = 52.f + 7.f * u(rng);
    s.translation = Eigen::Vector2f(background.cols / 2.f + 10.f * u(rng),
                                    background.rows / 2.f + 10.f * u(rng));
    s.params = Eigen::VectorXf(3);
    for (int k = 0; k < 3; ++k) s.params(k) = 1.5f * std::sqrt(truth.data().variances(k)) * u(rng);
    // The jaw only drops: a closed mouth cannot close further (its inner lips meet, and
    // "negative opening" would fold the mesh).
    s.params(0) = std::abs(s.params(0));
    return s;
  }
};

}  // namespace mimic::analysis::testing
