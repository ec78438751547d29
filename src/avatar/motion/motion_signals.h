// Motion signals: landmark tracks with the rigid head motion removed, in a canonical face frame,
// at the motion models' internal rate, and their displacements along per-marker axes.
//
// Thesis 5.1.3: "once rigid head motion has been canceled out, the visual trajectories of the
// markers are organized around rather well defined axes"; most markers move along one dominant
// axis, some (mainly around the mouth) need two. Here:
//  - every frame is aligned to the recording's neutral by a similarity Procrustes fit on the
//    markers that expressions barely move (eye corners, nose), so head translation, in-plane
//    rotation and scale disappear (out-of-plane rotation is not modelled: 2D data);
//  - the canonical frame puts the eye centres at (-0.5, 0) and (0.5, 0), image axes (y down):
//    displacements are in units of the inter-ocular distance ("iod"), comparable across people
//    and video resolutions;
//  - the neutral is the per-coordinate median of the aligned shapes (faces rest most of the time);
//  - axes are the principal directions of each marker's displacement pooled over recordings; a
//    second axis is kept when, after subtracting the tracker's jitter variance, it still explains
//    at least AxisOptions::secondAxisMinFraction of the marker's motion variance.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "avatar/motion/landmark_track.h"

namespace mimic::avatar {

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

// One recording in the canonical face frame, resampled at rateHz. Sample k is at
// firstTimestampUs + k / rateHz; valid[k] is 0 where the face was lost on either side.
struct FaceSignals {
  std::string name;
  double rateHz = kInternalRateHz;
  int64_t firstTimestampUs = 0;
  std::vector<Shape68> shapes;  // canonical frame (iod units), valid where valid[k]
  std::vector<uint8_t> valid;
  Shape68 neutral{};  // the recording's neutral in the canonical frame

  size_t size() const { return shapes.size(); }
};

// Aligns every tracked frame to the recording's neutral and resamples at rateHz (linear
// interpolation between the two neighbouring frames; invalid across a lost frame or a gap
// longer than maxGapUs). Fails when fewer than 10 frames were tracked.
core::Result<FaceSignals> alignAndResample(const LandmarkTrack& track,
                                           double rateHz = kInternalRateHz,
                                           int64_t maxGapUs = 100'000);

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

struct AxisOptions {
  double secondAxisMinFraction = 0.2;  // of the jitter-free variance, for a second axis
  // ...and at least this jitter-free std along it. Below that the residual 2D motion is mostly
  // out-of-plane head rotation, which a similarity alignment cannot remove (on the shipped
  // recordings it gives eyes and nose a spurious second axis of 0.015-0.03 iod; mouth and jaw
  // markers move 0.04-0.08 iod along theirs).
  double secondAxisMinStdIod = 0.035;
};

struct MarkerAxisStats {
  double variance[2] = {0, 0};  // principal variances (iod^2), largest first
  double jitterVariance = 0;    // per-coordinate tracker jitter estimate (iod^2)
  bool twoAxes = false;
};

// Fits the axes on the pooled displacements (shape - neutral) of all recordings.
// stats, if given, receives one entry per marker.
MarkerAxes fitMarkerAxes(std::span<const FaceSignals> recordings, const AxisOptions& options,
                         std::array<MarkerAxisStats, kMarkers>* stats = nullptr);

// Displacement along each axis, frames x axes, NaN where the frame is invalid.
Eigen::MatrixXd projectOnAxes(const FaceSignals& signals, const MarkerAxes& axes);

// Robust white-noise std of a signal from its second differences (MAD), ignoring NaNs:
// for x = s + w, w white with std sigma, x[k] - (x[k-1] + x[k+1]) / 2 has std sigma*sqrt(1.5).
double jitterStd(std::span<const double> signal);

}  // namespace mimic::avatar
