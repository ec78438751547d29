// Reduced expression database by bootstrapping: thesis 4.1.1, Algorithm 2.
//
// Start from the neutral; repeatedly build a PCA model on the selected frames, reconstruct
// every corpus frame with it, and add the frame with the highest reconstruction error. A PCA
// on k frames keeping all k-1 modes reconstructs a frame as its orthogonal projection on the
// affine hull of the selected frames, so the model is kept as an orthonormal basis of that
// hull, grown by one Gram-Schmidt step per added frame: O(N D) per iteration instead of a PCA.
// Reconstruction error = Euclidean norm of the residual in the space of the given vectors
// (appearance vectors c, or any feature vectors the caller passes). Pure function.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace mimic::analysis {

struct ReducedDatabaseStep {
  int addedFrame = -1;     // corpus index added at this step (step 0: the neutral)
  double meanError = 0;    // mean reconstruction error of the corpus after adding it
  double maxError = 0;     // largest reconstruction error after adding it
};

struct ReducedDatabase {
  std::vector<int> frames;                 // selected corpus indices, in selection order
  std::vector<ReducedDatabaseStep> steps;  // one per selected frame
};

// `samples`: D x N corpus; `neutralIndex` in [0, N). Stops after `maxElements` frames (default
// 35, as in the thesis) or earlier when every frame is reconstructed within `tolerance`
// (absolute, in the units of the samples).
ReducedDatabase selectReducedDatabase(const Eigen::MatrixXf& samples, int neutralIndex,
                                      int maxElements = 35, double tolerance = 1e-6);

}  // namespace mimic::analysis
