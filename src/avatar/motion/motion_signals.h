// Motion signals the runtime reads: the 68 markers as a shape (Shape68), the head alignment
// (similarity fit on the rigid markers), the canonical face frame, the internal update rate, and
// the per-marker axes the motion models move along (thesis 5.1.3). How recordings are brought
// into this frame and the axes fitted is avatar/learning/face_signals.h.
//
// Thesis 5.1.3: "once rigid head motion has been canceled out, the visual trajectories of the
// markers are organized around rather well defined axes"; most markers move along one dominant
// axis, some (mainly around the mouth) need two. Here:
//  - a shape is aligned to a reference by a similarity Procrustes fit on the markers that
//    expressions barely move (eye corners, nose), so head translation, in-plane rotation and
//    scale disappear (out-of-plane rotation is not modelled: 2D data);
//  - the canonical frame puts the eye centres at (-0.5, 0) and (0.5, 0), image axes (y down):
//    displacements are in units of the inter-ocular distance ("iod"), comparable across people
//    and video resolutions.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "analysis/landmarks/shape68.h"

namespace mimic::avatar {

constexpr int kMarkers = analysis::kNumLandmarks;  // 68 iBUG markers

using analysis::Shape68;  // the project's one 68-point type (analysis/landmarks/shape68.h)

// The motion models' fixed internal update rate. 25 Hz is the rate of the largest training
// recording (FGNet franck.webm); other recordings are resampled to it.
constexpr double kInternalRateHz = 25.0;

// x -> sR * x + t, with sR a scaled rotation (no reflection).
struct Similarity {
  Eigen::Matrix2d sR = Eigen::Matrix2d::Identity();
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const { return sR * p + t; }
};

// Least-squares similarity mapping from[indices] onto to[indices] (Umeyama, no reflection).
// Requires at least two distinct points.
Similarity fitSimilarity(const Shape68& from, const Shape68& to, std::span<const int> indices);

// Markers used for the head alignment: eye corners, nose bridge and nose base.
std::span<const int> rigidMarkerIndices();

// The similarity that puts a shape's eye centres at (-0.5, 0) and (0.5, 0).
Similarity canonicalFrame(const Shape68& shape);

struct MarkerAxis {
  int marker = 0;
  Eigen::Vector2d direction = Eigen::Vector2d::UnitY();  // unit, canonical frame
};

// Per-axis list plus, per marker, where its axes start and how many it has (1 or 2).
struct MarkerAxes {
  std::vector<MarkerAxis> axes;
  std::array<int, kMarkers> first{};
  std::array<int, kMarkers> count{};

  static MarkerAxes fromList(std::vector<MarkerAxis> axes);  // axes sorted by marker
  int size() const { return static_cast<int>(axes.size()); }
};

}  // namespace mimic::avatar
