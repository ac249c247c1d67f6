// Conjugate gradients preconditioned by the inverse 2×2 diagonal blocks, for the rotation
// tangent of the shell wall's Newton (Eq. 3.19–3.22; 2 rotations per node). That tangent is
// dominated by the node-local transverse shear term (h k G per unit area against the bending
// term's h³/12 per squared element size: about 1 % at α = 0.01, s = 5), so its 2×2 node blocks
// nearly invert it and CG converges in a few tens of iterations where a Cholesky factor of the
// same matrix costs hundreds of matrix-vector products. Negative curvature (an indefinite
// tangent far from equilibrium) is reported, not hidden: the caller then falls back to the
// shifted Cholesky factorisation. Every sum runs in a fixed order, so results do not depend on
// the thread count.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace capsim::wall {

struct BlockJacobiCgResult {
  enum class Status {
    kConverged,          ///< ‖K x − b‖₂ ≤ tolerance ‖b‖₂
    kNegativeCurvature,  ///< a search direction with pᵀ K p ≤ 0, or a 2×2 block not positive definite
    kNotConverged,       ///< max_iterations reached
  };
  Status status = Status::kConverged;
  int iterations = 0;
  double relative_residual = 0.0;  ///< ‖K x − b‖₂ / ‖b‖₂ of the recursion
};

/// Solves K x = b. K: symmetric, both triangles stored (compressed columns), size 2n with the
/// unknowns of node i at rows 2i, 2i+1. x is overwritten (started from zero). b = 0 gives x = 0.
BlockJacobiCgResult solve_block_jacobi_cg(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& b,
                                          double tolerance, int max_iterations, Eigen::VectorXd& x);

}  // namespace capsim::wall
