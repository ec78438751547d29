#include "analysis/person_model/expression_reader.h"

#include <cmath>

namespace mimic::analysis {

ExpressionReader::ExpressionReader(std::shared_ptr<const PersonModel> model)
    : model_(std::move(model)),
      aam_(model_->aam),
      manifold_(model_->manifold),
      controlMap_(model_->controlMap) {
  for (int i = 0; i < model_->manifold.embedding.cols(); ++i)
    angles_.push_back(diskAngle(model_->manifold, i));
}

core::Result<ExpressionReader> ExpressionReader::create(std::shared_ptr<const PersonModel> model) {
  if (!model) return core::fail("no person model");
  const SimplexFanData& fan = model->manifold;
  if (fan.dimension != 2 || fan.embedding.rows() != 2)
    return core::fail(model->sourceVideo + ": person model manifold is " +
                      std::to_string(fan.dimension) + "D; reading needs the 2D disk");
  const int na = model->aam.appearance.numModes();
  if (fan.neutral.size() != na || fan.directions.rows() != na ||
      fan.embedding.cols() != fan.directions.cols())
    return core::fail("person model: manifold and AAM sizes disagree");
  return ExpressionReader(std::move(model));
}

ExpressionReading ExpressionReader::readAppearance(const Eigen::VectorXf& c) const {
  const ManifoldProjection p = manifold_.project(c);
  ExpressionReading r;
  r.valid = true;
  r.point = {p.point.size() > 0 ? p.point[0] : 0.0f, p.point.size() > 1 ? p.point[1] : 0.0f};
  r.radius = p.radius;
  r.nearestDirection = p.nearestDirection;
  r.error = p.error;
  return r;
}

Eigen::VectorXf ExpressionReader::appearanceAt(cv::Point2f disk) const {
  const float norm = std::hypot(disk.x, disk.y);
  if (norm > 1) disk *= 1.0f / norm;
  Eigen::VectorXf point(2);
  point << disk.x, disk.y;
  return controlMap_.evaluate(point);
}

cv::Mat ExpressionReader::synthesizeAt(cv::Point2f disk, cv::Size size) const {
  return aam_.renderFace(appearanceAt(disk), size);
}

Shape68 ExpressionReader::shapeAt(cv::Point2f disk) const {
  return aam_.synthesizeShape(appearanceAt(disk));
}

Shape68 ExpressionReader::neutralShape() const {
  return aam_.synthesizeShape(model_->manifold.neutral);
}

const std::string& ExpressionReader::label(int direction) const {
  static const std::string kNone;
  const auto& labels = model_->labels;
  return direction >= 0 && direction < static_cast<int>(labels.size()) ? labels[direction] : kNone;
}

}  // namespace mimic::analysis
