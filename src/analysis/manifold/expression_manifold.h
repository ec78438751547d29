// The expression manifold: a fan of simplices around the neutral face (thesis 3.2.2).
//
// "For a manifold of dimensionality n, its structure will consist of a fan of connected
// n-simplices. Each simplex is formed by n + 1 vertices, with n of them corresponding to
// dominant directions and the last one being the neutral expression vertex."
//   n = 1: the segments neutral -> d_i (Figure 3.12's "1D": the discrete set of directions);
//   n = 2: triangles (neutral, d_i, d_i+1) along the cyclic order minimising the summed angle
//          (eq. 3.7, a TSP); the directions sit on the unit circle of the control disk;
//   n >= 3: neutral + each cell of a sphere mesh of the directions (sphere_mesh.h).
// Projection (3.2.2.3): the closest point over all simplices of the clamped orthogonal
// projection (simplex_projection.h). It yields the low-dimensional point on the unit disk/ball
// (the "unfolded" manifold of 3.2.3.2), whose radius is the intensity: the weight mass of the
// directions (0 at the neutral, 1 on a direction's extreme expression).
//
// SimplexFanData is the serialisable description; ExpressionManifold precomputes Gram
// matrices from it and is immutable: project() is const and safe from many threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/manifold/dominant_directions.h"
#include "core/error.h"

namespace mimic::analysis {

enum class DiskLayout {
  kUniform,           // direction k of the cyclic order at angle 2 pi k / n_d
  kAngleProportional  // spacing proportional to the appearance-space angle between neighbours
};

struct SimplexFanOptions {
  DiskLayout diskLayout = DiskLayout::kUniform;
  uint64_t tspSeed = 1;
};

struct SimplexFanData {
  int dimension = 2;               // n
  Eigen::VectorXf neutral;         // N_a
  Eigen::MatrixXf directions;      // N_a x n_d (vertex i = neutral + directions.col(i))
  Eigen::MatrixXi simplices;       // n x n_s: direction indices of each simplex
  // Control-space position of each direction: 2 x n_d on the unit circle (n = 2), n x n_d on
  // S^(n-1) (n >= 3), 1 x n_d of ones (n = 1).
  Eigen::MatrixXf embedding;
  std::vector<int> cyclicOrder;    // n = 2: the TSP order (simplex k joins order[k], order[k+1])
  double embeddingCost = 0;        // summed angle (n = 2) or solid angle (n = 3)
};

// Builds the fan of dimension n (1..8 and <= N_a). Fails when there are too few directions
// (n = 2 needs 3, n >= 3 needs n + 1) or the sphere mesh cannot be built.
core::Result<SimplexFanData> buildSimplexFan(const DominantDirections& directions, int dimension,
                                             const SimplexFanOptions& options = {});

// Angle on the disk (radians, counter-clockwise from +x, in (-pi, pi]) of direction k of a 2D
// fan: where the direction's ray is drawn and where a reading of it lands.
float diskAngle(const SimplexFanData& fan, int k);

struct ManifoldProjection {
  Eigen::VectorXf point;       // control-space coordinates (2D disk, nD ball; 1D: intensity)
  float radius = 0;            // intensity = sum of direction weights, in [0, 1]
  int simplex = -1;            // index into SimplexFanData::simplices
  Eigen::VectorXf weights;     // n: barycentric weights of the simplex's directions
  int nearestDirection = -1;   // direction of largest weight; -1 exactly at the neutral
  float error = 0;             // || c - onManifold ||
  Eigen::VectorXf onManifold;  // the projected point in appearance space
};

class ExpressionManifold {
 public:
  explicit ExpressionManifold(SimplexFanData data);

  const SimplexFanData& data() const { return data_; }
  int dimension() const { return data_.dimension; }
  int numSimplices() const { return static_cast<int>(data_.simplices.cols()); }

  // Projection of appearance vector c (N_a) on the closest simplex (ties: lowest index).
  ManifoldProjection project(const Eigen::VectorXf& c) const;

  // Appearance-space point of direction weights `weights` on simplex `simplex`.
  Eigen::VectorXf pointOnSimplex(int simplex, const Eigen::VectorXf& weights) const;

 private:
  Eigen::VectorXf controlPoint(int simplex, const Eigen::VectorXd& w) const;

  SimplexFanData data_;
  Eigen::MatrixXd directionsT_;          // n_d x N_a (double)
  std::vector<Eigen::MatrixXd> grams_;   // per simplex, (n+1) x (n+1), vertex 0 = neutral
  std::vector<double> circleAngles_;     // n = 2: angle of each direction on the disk
};

// Figure 3.12: projection errors of a corpus for manifold dimensions 1..maxDimension.
struct DimensionalityRow {
  int dimension = 0;
  bool available = false;   // false when the fan could not be built (`reason` says why)
  std::string reason;
  int numSimplices = 0;
  double meanError = 0;
  double p98Error = 0;      // 98th percentile: 98% of the frames project closer
};

std::vector<DimensionalityRow> dimensionalityStudy(const Eigen::MatrixXf& samples,
                                                   const DominantDirections& directions,
                                                   int maxDimension = 8,
                                                   const SimplexFanOptions& options = {});

}  // namespace mimic::analysis
