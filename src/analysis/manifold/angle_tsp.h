// Cyclic ordering of dominant directions minimising the summed angle: thesis eq. 3.7.
//
// "In 2D, we search to order directions d_i in a sequence so that the accumulated angle between
// consecutive directions is minimized. This is the exact formulation of the ... Traveling
// Salesman Problem." The thesis used simulated annealing; here the heuristic is nearest-
// neighbour tours from every start city, improved by 2-opt and Or-opt moves to a local
// optimum, then iterated local search (random double-bridge kicks, seeded, deterministic).
// An exact Held-Karp dynamic programme (O(2^n n^2), n <= 16) checks it in tests.
// Pure functions, re-entrant.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace mimic::analysis {

struct Tour {
  std::vector<int> order;  // a cyclic permutation of 0..n-1, canonical: starts at 0 and
                           // order[1] < order[n-1] (the reversed tour is the same cycle)
  double cost = 0;         // sum of cost(order[k], order[k+1]) with wrap-around
};

// Angle (radians, in [0, pi]) between every pair of columns of `directions` (D x n, non-zero).
Eigen::MatrixXd angleMatrix(const Eigen::MatrixXf& directions);

double tourCost(const Eigen::MatrixXd& cost, const std::vector<int>& order);

// Symmetric cost matrix (n x n, n >= 1). `kicks` < 0 means 20 n iterated-local-search kicks.
Tour solveTspHeuristic(const Eigen::MatrixXd& cost, uint64_t seed = 1, int kicks = -1);

// Exact optimum by Held-Karp; asserts n <= 16.
Tour solveTspExact(const Eigen::MatrixXd& cost);

}  // namespace mimic::analysis
