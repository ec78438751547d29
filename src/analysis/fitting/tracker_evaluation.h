// Comparing two landmark tracks of the same frames (issue 10's bars for the AAM tracker against
// dlib): agreement, jitter and lag, all normalised by the inter-ocular distance (outer eye
// corners, iBUG points 36 and 45) of the reference track.
//
//   agreement: per frame where both tracks are valid, mean_j |a_j - b_j| / iod(b) (the normalised
//     mean error of 300-W and menpo), summarised by its mean and median over the frames;
//   jitter: per landmark and per three consecutive frames where the track is valid,
//     |x_{t+1} - 2 x_t + x_{t-1}| / iod(b_t) (the second difference: what a still or uniformly
//     moving face would not have), the median over landmarks and triples; computed for both
//     tracks on the same triples (where both are valid in all three frames);
//   lag: the shift tau (frames, sub-frame by a parabola through the best integer shift) that
//     minimises the mean squared distance between a(t) and b(t - tau); > 0 when a trails b.
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <vector>

#include "analysis/aam/shape_alignment.h"

namespace mimic::analysis {

using LandmarkTrack2d = std::vector<std::optional<Shape68>>;

struct TrackComparison {
  int framesBoth = 0;      // frames where both are valid
  double nmeMean = 0, nmeMedian = 0;
  int triples = 0;         // triples where both are valid in all three frames
  double jitter = 0, referenceJitter = 0;  // median second difference / iod: a's and b's
};

float interOcular(const Shape68& landmarks);

TrackComparison compareTracks(const LandmarkTrack2d& a, const LandmarkTrack2d& reference);

// Requires maxLagFrames >= 1. Frames where either track is invalid are skipped.
double estimateLagFrames(const LandmarkTrack2d& a, const LandmarkTrack2d& reference,
                         int maxLagFrames = 5);

}  // namespace mimic::analysis
