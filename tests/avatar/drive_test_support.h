// What the drive tests share: the generated default head, the shipped dynamics, the synthetic
// person model of the app tests (four planted expressions, no video to track) and faces made
// from the default head's own landmark geometry, so the expected weights are known.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <string>

#include "../app/synthetic_person.h"
#include "analysis/fitting/face_fit.h"
#include "analysis/manifold/reduced_database.h"
#include "analysis/person_model/expression_reader.h"
#include "avatar/drive/expression_solver.h"
#include "avatar/drive/marker_motion.h"
#include "avatar/model/default_head.h"
#include "avatar/motion/dynamics_params.h"

namespace mimic::avatar::testing {

inline const AvatarModel& defaultHead() {
  static const AvatarModel model = toAvatarModel(buildDefaultHead());
  return model;
}

inline const DynamicsParams& shippedDynamics() {
  static const DynamicsParams params = [] {
    auto p = loadDynamics(std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json");
    EXPECT_TRUE(p) << p.error().message;
    return p ? *p : makeGenericDynamics();
  }();
  return params;
}

// The synthetic person model with its reduced database (thesis 4.1.1, as calibration selects
// it), which the avatar's expression space and the maps A and CMa are built from.
inline const analysis::ExpressionReader& syntheticReader() {
  static const analysis::ExpressionReader reader = [] {
    analysis::PersonModel m = app::testing::syntheticPersonModel();
    m.reducedDatabase = analysis::selectReducedDatabase(m.corpus, m.directions.neutralIndex);
    auto r = analysis::ExpressionReader::create(
        std::make_shared<const analysis::PersonModel>(std::move(m)));
    EXPECT_TRUE(r) << r.error().message;
    return std::move(*r);
  }();
  return reader;
}

// The animated markers on the shipped dynamics, as AvatarDriver makes them.
inline MarkerMotion shippedMarkerMotion(uint64_t seed) {
  return MarkerMotion(*MotionModels::create(shippedDynamics(), seed), shippedDynamics().neutral);
}

inline ExpressionSolver defaultHeadSolver() {
  auto created = ExpressionSolver::create(defaultHead(), false);
  EXPECT_TRUE(created && created->solver) << (created ? created->note : created.error().message);
  return std::move(*created->solver);
}

inline float weightOf(std::span<const float> w, const char* channel) {
  return w[static_cast<size_t>(*defaultHead().findChannel(channel))];
}
inline float smileOf(std::span<const float> w) {
  return 0.5f * (weightOf(w, "mouthSmileLeft") + weightOf(w, "mouthSmileRight"));
}

// A tracked face whose landmarks are the default head's at `weights` (canonical frame, scaled to
// 80 px between the eye centres and placed in a 640x480 image).
inline analysis::FaceFit headFace(const ExpressionSolver& solver, std::span<const float> weights) {
  Shape68 d{};
  solver.displacementOf(weights, d);
  analysis::FaceFit f;
  f.status = analysis::FitStatus::kOk;
  for (int i = 0; i < kMarkers; ++i) {
    const Eigen::Vector2d p = solver.retargeter().neutral()[i] + d[i];
    f.landmarksPx[i] = analysis::toVector2d(cv::Point2f(static_cast<float>(320 + 80 * p.x()),
                                                        static_cast<float>(240 + 80 * p.y())));
  }
  return f;
}

// The reading of full joy on the synthetic person's disk (its planted joy direction, radius 1).
inline analysis::ExpressionReading joyReading() {
  const analysis::ExpressionReader& reader = syntheticReader();
  const auto& labels = reader.model().labels;
  const size_t joy = static_cast<size_t>(std::find(labels.begin(), labels.end(), "joy") - labels.begin());
  EXPECT_LT(joy, labels.size()) << "the synthetic model plants a joy direction";
  analysis::ExpressionReading r;
  if (joy >= labels.size()) return r;
  const float a = reader.directionAngles()[joy];
  r.valid = true;
  r.point = {std::cos(a), std::sin(a)};
  r.radius = 1;
  r.nearestDirection = static_cast<int>(joy);
  return r;
}

}  // namespace mimic::avatar::testing
