// Motion signals learned from recordings (thesis 5.1.3): landmark tracks with the rigid head
// motion removed, in the canonical face frame (motion_signals.h), at the motion models' internal
// rate, and their displacements along per-marker axes.
//  - every frame is aligned to the recording's neutral by fitSimilarity on rigidMarkerIndices();
//  - the neutral is the per-coordinate median of the aligned shapes (faces rest most of the time);
//  - axes are the principal directions of each marker's displacement pooled over recordings; a
//    second axis is kept when, after subtracting the tracker's jitter variance, it still explains
//    at least AxisOptions::secondAxisMinFraction of the marker's motion variance.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "avatar/learning/landmark_track.h"
#include "avatar/motion/motion_signals.h"
#include "core/error.h"

namespace mimic::avatar {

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
