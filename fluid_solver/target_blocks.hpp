// The blocked, OpenMP-parallel loop over collocation targets that the single and double layer
// share. Blocks hold kTargetBlock targets (even), so the two-target batch kernels pair the same
// targets whatever the thread count: results do not depend on it. Targets are handed to the
// kernels as structure-of-arrays coordinates.
#pragma once

#include <algorithm>
#include <vector>

#include "geometry/mesh.hpp"

namespace capsim::fluid {

inline constexpr int kTargetBlock = 16;

/// Target coordinates as structure of arrays (the batch kernels' layout), from X (#nodes×3).
struct TargetArrays {
  std::vector<double> x, y, z;
  explicit TargetArrays(const geo::Points& X) : x(X.rows()), y(X.rows()), z(X.rows()) {
    for (Eigen::Index i = 0; i < X.rows(); ++i) x[i] = X(i, 0), y[i] = X(i, 1), z[i] = X(i, 2);
  }
};

/// body(scratch, i0, i1) for every block [i0, i1) of the `num_targets` targets, in parallel
/// (dynamic schedule); each thread owns one default-constructed Scratch for its blocks.
template <class Scratch, class Body>
void for_each_target_block(int num_targets, Body&& body) {
  const int nblocks = (num_targets + kTargetBlock - 1) / kTargetBlock;
#pragma omp parallel
  {
    Scratch scratch;
#pragma omp for schedule(dynamic, 1)
    for (int b = 0; b < nblocks; ++b) body(scratch, b * kTargetBlock, std::min(num_targets, (b + 1) * kTargetBlock));
  }
}

/// Scratch for loops that need none.
struct NoScratch {};

}  // namespace capsim::fluid
