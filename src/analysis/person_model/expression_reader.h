// Expression reading (thesis 6.2): a face's appearance vector -> a point on the person's
// expression manifold.
//
// The appearance vector c comes with the frame's FaceFit (fitting/fit_tracker.h: pose-free from
// the 2.5D AAM fitter, or the AAM projection of 2D landmarks for older models); readAppearance()
// projects it on the 2D simplex fan (ExpressionManifold::project): disk coordinates, intensity
// (radius), nearest dominant direction and its label, and the projection error. The inverse,
// for interactive control (4.3.3): a disk point -> appearance vector through the TPS control map
// -> the person's face synthesised by the AAM.
//
// Immutable after create(); readAppearance() and synthesizeAt() are const and safe from many
// threads. Cost: the simplex projection, a few microseconds (BM_ManifoldProject).
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "analysis/aam/aam_model.h"
#include "analysis/manifold/control_map.h"
#include "analysis/manifold/expression_manifold.h"
#include "analysis/person_model/person_model.h"
#include "core/error.h"

namespace mimic::analysis {

struct ExpressionReading {
  bool valid = false;          // false when the face was not tracked
  cv::Point2f point{0, 0};     // disk coordinates (|point| <= 1, counter-clockwise angles)
  float radius = 0;            // intensity in [0, 1]
  int nearestDirection = -1;   // -1 at the neutral
  float error = 0;             // appearance-space distance to the manifold
};

class ExpressionReader {
 public:
  // Fails when the model's manifold is not 2D (the disk) or its parts disagree in size.
  static core::Result<ExpressionReader> create(std::shared_ptr<const PersonModel> model);

  // The reading of an appearance vector (N_a values, as FaceFit::appearance).
  ExpressionReading readAppearance(const Eigen::VectorXf& c) const;

  // The person's face (grey, `size`) synthesised at disk point `disk` (clamped to the disk).
  cv::Mat synthesizeAt(cv::Point2f disk, cv::Size size) const;
  // The 68-point shape there (AAM reference-frame pixels), and at the manifold's neutral.
  Shape68 shapeAt(cv::Point2f disk) const;
  Shape68 neutralShape() const;

  const PersonModel& model() const { return *model_; }
  const AamModel& aam() const { return aam_; }
  // Angle (radians, counter-clockwise from +x) of each dominant direction on the disk.
  const std::vector<float>& directionAngles() const { return angles_; }
  // The label of direction i, or "" for -1.
  const std::string& label(int direction) const;

 private:
  ExpressionReader(std::shared_ptr<const PersonModel> model);
  Eigen::VectorXf appearanceAt(cv::Point2f disk) const;
  std::shared_ptr<const PersonModel> model_;
  AamModel aam_;
  ExpressionManifold manifold_;
  ThinPlateSpline controlMap_;
  std::vector<float> angles_;
};

}  // namespace mimic::analysis
