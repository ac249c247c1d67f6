// Thin-shell capsule wall (seed section 2.3.4 and 3.3): the shear–membrane–bending model
//   W(x, θ) = W_m(x) + W_bs(x, θ)                                       (Eq. 2.53–2.54)
// with W_m the membrane-law energy of the P1 mid-surface (the MembraneSolver elements,
// independent of the rotations) and W_bs the bending + transverse-shear energy of the
// geometrically nonlinear plain MITC3 element with Hooke C0, D0 (mitc3_bending_shear,
// evaluated in its closed form mitc3_rotation_response).
// Given the mid-surface positions x, the rotations solve R_θ = ∂W_bs/∂θ = 0 by Newton
// (Eq. 3.19–3.22, warm-started from the directors passed in; increments by block-Jacobi CG,
// rotation_tangent.hpp), then the load solves
// M q = R_s = ∂W/∂x (Eq. 3.18a) with the options' mass of the current surface (lumped row-sum, a
// scene's P1 default, or the consistent mass of Eq. 3.7; MembraneOptions). At R_θ = 0,
// R_s is the total derivative dW(x, θ(x))/dx, so the load is conservative.
// Units (docs/architecture.md): G_s = 1/Ca_s, thickness h = α (ℓ = 1), bulk G = G_s/α, E = 2G(1+ν); the
// membrane law carries G_s. Sign convention as MembraneSolver: q is the load BY the fluids ON
// the wall (outward for an inflated capsule).
// Directors: the reference ones are the mesh's vertex normals (Max weights); the state is the
// current director of every node (#nodes×3, unit). The frames v1, v2 only parametrise the
// increments, so the energy depends on the directors alone and any frame ⟂ to them works.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "common/deadline.hpp"
#include "geometry/mesh.hpp"
#include "shell_solver/laws/law.hpp"
#include "shell_solver/membrane_solver.hpp"

namespace capsim::wall {

/// The membrane's options (MembraneOptions) are the mid-surface's: law (Eq. 2.53), shear_modulus
/// G_s = 1/Ca_s, skalak_c, the load's mass (mass; quadrature_degree is for P2
/// meshes and unused here); poisson is ν of the bending/shear Hooke part, in [0, 0.5], and also
/// ν_s of the generalized Hooke membrane law ((α ℓ) C0 = ∂²w_s/∂γ², Eq. 2.53). The shell adds:
struct ShellWallOptions : MembraneOptions {
  double thickness = 0.01;    ///< α = h/ℓ > 0
  double shear_factor = 1.0;  ///< k in D0 = 4 k G A^{αλ}; the seed's Eq. 2.49 has k = 1
  /// Newton stops once the applied increment has ‖Δθ‖∞ ≤ tolerance (Eq. 3.22, seed: 1e-7); by
  /// the quadratic convergence the rotations left are then O(tolerance²) off.
  double tolerance = 1e-8;
  int max_iterations = 25;
  /// Solve every Newton increment with the (shifted) Cholesky factor instead of block-Jacobi CG
  /// first (rotation_tangent.hpp); the two agree to the CG tolerance. For tests and benchmarks.
  bool direct_rotation_solve = false;
  /// Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

struct ShellWallResult {
  WallStatus status = WallStatus::kOk;
  std::string message;
  geo::Points load;              ///< #nodes×3 q
  geo::Points internal_force;    ///< #nodes×3 R_s = ∂W/∂x (= M q)
  geo::Points directors;         ///< #nodes×3 converged directors (the state for the next call)
  double energy = 0.0;           ///< W_m + W_bs
  double membrane_energy = 0.0;  ///< W_m
  double bending_energy = 0.0;   ///< W_bs (bending + transverse shear)
  double tension_min = 0.0;      ///< membrane-law principal tensions (as MembraneResult)
  double tension_max = 0.0;
  Eigen::VectorXd node_tension_min, node_tension_max;
  int newton_iterations = 0;              ///< Newton iterations on the rotations
  std::vector<double> newton_increments;  ///< ‖Δθ‖∞ of each iteration (convergence diagnostics)
  double rotation_residual = 0.0;         ///< final ‖R_θ‖∞
  int cg_iterations = 0;                  ///< CG iterations over all increments (those by the Cholesky factor count 0)
};

class ShellWallSolver {
 public:
  /// reference: P1 mesh (order 1) of the stress-free mid-surface. Throws std::invalid_argument.
  ShellWallSolver(const geo::Mesh& reference, const ShellWallOptions& options);
  ~ShellWallSolver();
  ShellWallSolver(ShellWallSolver&&) noexcept;
  ShellWallSolver& operator=(ShellWallSolver&&) noexcept;

  /// Load at positions x (#nodes×3), Newton on the rotations started from `directors`
  /// (#nodes×3, the previous result's; empty: the vertex normals of x). Throws std::invalid_argument on wrong sizes;
  /// non-finite input, a degenerate element, Newton not converging or a failed factorisation
  /// give status = kNumericalFailure with a message; a Newton still iterating at `deadline`
  /// stops with kDeadlineExceeded. Calls are serialised (thread-safe).
  ShellWallResult evaluate(const geo::Points& x, const geo::Points& directors = geo::Points(),
                           const common::Deadline& deadline = common::Deadline()) const;

  /// Reference directors (unit vertex normals of the reference mesh).
  const geo::Points& reference_directors() const;
  const ShellWallOptions& options() const;
  int num_nodes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace capsim::wall
