// Neutral expression and dominant directions of an appearance corpus: thesis 3.2.1-3.2.2.1.
//
// The corpus is a point cloud in appearance space (one column c per frame). Expressions
// radiate from the neutral face along a few dominant directions; their extreme samples are on
// the convex hull of the cloud taken on the first `hullDims` dimensions (thesis: 8, ~75% of
// the variance). Neighbouring hull samples are merged into one direction by mean-shift.
// Pure functions, re-entrant.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/error.h"

namespace mimic::analysis {

enum class HullMethod {
  kQhull,  // every vertex of the exact hull (Qhull), each with weight 1; slow beyond ~5D
           // on thousands of frames (an 8D hull of 1200 noisy frames takes ~40 s)
  kRandomProjections,  // maximisers of random linear functions, weighted by hit count
};

struct DominantDirectionOptions {
  int hullDims = 8;  // hull on the first dims of c (clamped to the dimension of c)
  HullMethod hullMethod = HullMethod::kRandomProjections;
  int numProjections = 20000;
  uint64_t seed = 1;
  // Mean-shift on the hull samples' unit directions (from the neutral, all dims of c), with a
  // Gaussian kernel exp(-theta^2 / (2 h^2)) of the angle theta; h in radians. Hull samples
  // whose modes end within h/2 of each other form one dominant direction; an isolated sample
  // stays its own mode.
  double bandwidthRad = 0.35;
  // The direction of a mode is the weighted mean of its members that reach at least 90% as
  // far along the mode as its furthest member (the extreme expressions of that direction).
  // Modes carrying less than this fraction of the total hull weight are dropped (noise on the
  // hull). With kQhull every vertex weighs 1, so 0 keeps all modes, as in the thesis.
  double minModeWeight = 0.02;
  // Neutral: index of the neutral frame, or < 0 for automatic (see chooseNeutral).
  int neutralIndex = -1;
  double neutralCandidateFraction = 0.2;
};

struct DominantDirections {
  int neutralIndex = -1;
  Eigen::VectorXf neutral;           // c of the neutral frame
  Eigen::MatrixXf directions;        // N_a x n_d: extreme expression minus neutral, by weight
  Eigen::VectorXf weights;           // n_d: hull weight merged into each direction
  std::vector<int> representative;   // n_d: corpus frame closest to neutral + direction
  std::vector<int> hullVertices;     // corpus frames found on the hull (all modes)
  int numDirections() const { return static_cast<int>(directions.cols()); }
};

// Automatic neutral: the least-deformed frames are taken as the `candidateFraction` of the
// corpus closest to the coordinate-wise median of c (the median is robust to the expressive
// minority and, in a calibration video where the face rests most of the time, lies near rest);
// the neutral is the medoid of those candidates (the candidate with the smallest summed
// distance to the others), i.e. the centre of the densest low-intensity region.
int chooseNeutral(const Eigen::MatrixXf& samples, double candidateFraction = 0.2);

// `samples`: N_a x N appearance vectors (N >= hullDims + 2). Fails when the hull cannot be
// computed or no direction survives.
core::Result<DominantDirections> findDominantDirections(const Eigen::MatrixXf& samples,
                                                        const DominantDirectionOptions& options = {});

}  // namespace mimic::analysis
