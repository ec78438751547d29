#include "analysis/landmarks/shape68.h"

#include <cassert>

namespace mimic::analysis {

Shape68 zeroShape68() {
  Shape68 s;
  s.fill(Eigen::Vector2d::Zero());
  return s;
}

Eigen::VectorXf toShapeVector(const Shape68& points) {
  Eigen::VectorXf v(2 * kNumLandmarks);
  for (int i = 0; i < kNumLandmarks; ++i) {
    v(2 * i) = static_cast<float>(points[i].x());
    v(2 * i + 1) = static_cast<float>(points[i].y());
  }
  return v;
}

Shape68 toShape68(const Eigen::VectorXf& shape) {
  assert(shape.size() == 2 * kNumLandmarks && "toShape68: need 136 values");
  Shape68 out;
  for (int i = 0; i < kNumLandmarks; ++i) out[i] = {shape(2 * i), shape(2 * i + 1)};
  return out;
}

}  // namespace mimic::analysis
