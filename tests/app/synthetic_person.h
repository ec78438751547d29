// A small synthetic person model for the app tests: the generic 68-point face with four
// planted expressions (joy, surprise, anger, sadness, at random intensities) over a fixed
// textured background, through the same steps as calibratePerson (AAM, corpus projection,
// dominant directions, 2D fan, control map, labels), so no video has to be tracked.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/aam/aam_model.h"
#include "analysis/aam/synthetic_face.h"
#include "analysis/manifold/control_map.h"
#include "analysis/manifold/expression_labels.h"
#include "analysis/manifold/expression_manifold.h"
#include "analysis/person_model/person_model.h"

namespace mimic::app::testing {

using analysis::Shape68;

// Planted expressions (the deformations of tests/analysis/manifold_labels_test.cpp, for a face
// of ~40 units between the eye centres), scaled by `s`.
inline Shape68 moved(Shape68 p, std::initializer_list<int> idx, float dx, float dy) {
  for (int i : idx) p[i] = analysis::toVector2d(analysis::toPoint2f(p[i]) + cv::Point2f(dx, dy));
  return p;
}
inline Shape68 expression(const Shape68& n, int which, float s) {
  switch (which) {
    case 0: {  // joy
      Shape68 p = moved(n, {48}, -3.f * s, -3.f * s);
      p = moved(p, {54}, 3.f * s, -3.f * s);
      return moved(p, {41, 40, 47, 46}, 0.f, -1.f * s);
    }
    case 1: {  // surprise
      Shape68 p = moved(n, {17, 18, 19, 20, 21, 22, 23, 24, 25, 26}, 0.f, -5.f * s);
      return moved(p, {56, 57, 58, 65, 66, 67, 5, 6, 7, 8, 9, 10, 11}, 0.f, 8.f * s);
    }
    case 2: {  // anger
      Shape68 p = moved(n, {17, 18, 19, 20, 21}, 1.5f * s, 3.f * s);
      return moved(p, {22, 23, 24, 25, 26}, -1.5f * s, 3.f * s);
    }
    default: {  // sadness
      Shape68 p = moved(n, {48, 54}, 0.f, 3.f * s);
      return moved(p, {21, 22}, 0.f, -3.f * s);
    }
  }
}

inline analysis::PersonModel syntheticPersonModel() {
  constexpr float kScale = 1.6f;
  const cv::Point2f centre(110.f, 120.f);
  // A fixed, smoothly varying background: the texture the AAM samples changes with the shape.
  cv::Mat image(240, 220, CV_8UC1);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      image.at<uchar>(y, x) = cv::saturate_cast<uchar>(
          128 + 60 * std::sin(x / 9.0) * std::cos(y / 13.0) + 0.2 * (y - 120));
  const Shape68 neutral = analysis::syntheticFrontalFace();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> intensity(0.25f, 1.f);
  std::normal_distribution<float> jitter(0.f, 0.05f);
  std::vector<analysis::AamSample> samples;
  analysis::PersonModel m;
  auto add = [&](Shape68 face) {
    for (Eigen::Vector2d& q : face) {
      const cv::Point2f p = analysis::toPoint2f(q);
      q = analysis::toVector2d(centre + kScale * (p + cv::Point2f(jitter(rng), jitter(rng))));
    }
    samples.push_back({image, face, {}});
    m.corpusSeq.push_back(static_cast<int64_t>(m.corpusSeq.size()) * 2);
  };
  for (int i = 0; i < 12; ++i) add(neutral);
  for (int i = 0; i < 40; ++i) add(expression(neutral, i % 4, intensity(rng)));
  for (int e = 0; e < 4; ++e) add(expression(neutral, e, 1.f));

  const analysis::AamModel aam = analysis::buildAam(samples);
  m.sourceVideo = "synthetic";
  m.framesRead = static_cast<int>(2 * samples.size());
  m.corpus.resize(aam.numAppearanceModes(), static_cast<Eigen::Index>(samples.size()));
  for (size_t i = 0; i < samples.size(); ++i)
    m.corpus.col(static_cast<Eigen::Index>(i)) = aam.project(image, samples[i].landmarksPx);
  analysis::DominantDirectionOptions options;
  options.neutralIndex = 0;
  auto dirs = analysis::findDominantDirections(m.corpus, options);
  EXPECT_TRUE(dirs.has_value()) << dirs.error().message;
  m.directions = std::move(*dirs);
  auto fan = analysis::buildSimplexFan(m.directions, 2);
  EXPECT_TRUE(fan.has_value()) << fan.error().message;
  m.manifold = std::move(*fan);
  m.dimensionality = analysis::dimensionalityStudy(m.corpus, m.directions, 3);
  m.controlMap = analysis::fitControlMap(m.manifold, 0.f).data();
  for (const analysis::ExpressionLabel& l : analysis::labelDirections(aam, m.directions))
    m.labels.push_back(l.label);
  m.aam = aam.data();
  return m;
}

}  // namespace mimic::app::testing
