#include "analysis/aam/synthetic_face.h"

#include <array>
#include <cmath>
#include <numbers>

namespace mimic::analysis {

Shape68 syntheticFrontalFace(float scale, cv::Point2f centre) {
  std::array<cv::Point2f, kNumLandmarks> p;  // float, as the face has always been drawn
  // Jaw 0-16: lower half of an ellipse from the image-left temple to the image-right one.
  for (int i = 0; i <= 16; ++i) {
    const float t = std::numbers::pi_v<float> * (1.f + i / 16.f);
    p[i] = {45.f * std::cos(t), -5.f - 60.f * std::sin(t)};
  }
  // Brows 17-21 (outer to inner, image left) and 22-26 (inner to outer).
  for (int i = 0; i < 5; ++i) {
    const float arch = 5.f * std::sin(std::numbers::pi_v<float> * (i + 0.5f) / 5.f);
    p[17 + i] = {-38.f + 7.5f * i, -24.f - arch};
    p[26 - i] = {38.f - 7.5f * i, -24.f - arch};
  }
  for (int i = 0; i < 4; ++i) p[27 + i] = {0.f, -16.f + 8.f * i};  // nose bridge, 30 = tip
  const float nx[5] = {-9.f, -4.5f, 0.f, 4.5f, 9.f};
  const float ny[5] = {13.f, 14.5f, 15.f, 14.5f, 13.f};
  for (int i = 0; i < 5; ++i) p[31 + i] = {nx[i], ny[i]};
  const cv::Point2f eye[6] = {{-10, 0}, {-3, -3}, {3, -3}, {10, 0}, {3, 3}, {-3, 3}};
  const int mirror[6] = {3, 2, 1, 0, 5, 4};  // iBUG left eye starts at its inner corner
  for (int i = 0; i < 6; ++i) {
    p[36 + i] = {-20.f + eye[i].x, -10.f + eye[i].y};  // right eye, outer corner first
    p[42 + i] = {20.f - eye[mirror[i]].x, -10.f + eye[mirror[i]].y};
  }
  const cv::Point2f outer[12] = {{-20, 32}, {-13, 28}, {-5, 26}, {0, 27}, {5, 26}, {13, 28},
                                 {20, 32},  {13, 37},  {5, 39},  {0, 40}, {-5, 39}, {-13, 37}};
  for (int i = 0; i < 12; ++i) p[48 + i] = outer[i];
  const cv::Point2f inner[8] = {{-16, 32}, {-6, 31}, {0, 31}, {6, 31},
                                {16, 32},  {6, 33},  {0, 33}, {-6, 33}};
  for (int i = 0; i < 8; ++i) p[60 + i] = inner[i];
  Shape68 out;
  for (int i = 0; i < kNumLandmarks; ++i)
    out[i] = toVector2d({centre.x + scale * p[i].x, centre.y + scale * p[i].y});
  return out;
}

}  // namespace mimic::analysis
