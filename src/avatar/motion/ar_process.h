// Autoregressive model of the normalised command noise (thesis 5.2.2.2: "autoregressive
// processes of order three provide a satisfying approximation of the spectral attributes of the
// measured noise", identified following Box-Jenkins).
//
//   n[k] = sum_{i=1..p} phi_i n[k-i] + w[k],   w white, std sigmaW
//
// The process is estimated from recordings by avatar/learning/ar_fit.h.
// The process is taken as zero-mean (no mean is removed): eq. 5.6 multiplies the command by
// (1 + n), so a mean would be a gain error, not noise.
#pragma once

#include <span>
#include <vector>

#include "avatar/motion/motion_rng.h"

namespace mimic::avatar {

struct ArProcess {
  std::vector<double> phi;  // phi_1..phi_p
  double sigmaW = 0;        // innovation std

  bool isStationary() const;     // all roots of 1 - sum phi_i z^-i inside the unit circle
  double stationaryStd() const;  // std of n; +inf when not stationary
};

// n samples of the process after burnIn samples from rest. Allocates (training/tests only).
std::vector<double> generateAr(const ArProcess& process, size_t n, MotionRng& rng,
                               int burnIn = 500);

}  // namespace mimic::avatar
