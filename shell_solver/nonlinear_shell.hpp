// Geometrically nonlinear static MITC3 shell: assembly of the energy, internal force and exact
// tangent over a mesh, the configuration update (x += Δu, directors rotated by Rodrigues'
// formula, never added to), and a load-controlled Newton solve with the CHOLMOD analysis
// done once and a factorisation per iterate (seed Eq. 3.18–3.22 with a prescribed load).
// Convention: DOF layout as in linear_shell.hpp; rotation DOFs are increments about the
// CURRENT director frame of each node.
#pragma once

#include <functional>
#include <string>

#include "shell_solver/linear_shell.hpp"

namespace capsim::wall {

/// Current configuration of a ShellModel.
struct ShellConfiguration {
  Eigen::MatrixX3d x;                 ///< #nodes×3 current mid-surface positions
  std::vector<DirectorFrame> frames;  ///< #nodes current director frames
  /// The undeformed configuration of `model`.
  static ShellConfiguration reference(const ShellModel& model);
};

struct NonlinearAssembly {
  double energy = 0.0;
  Eigen::VectorXd internal_force;       ///< num_dofs
  Eigen::SparseMatrix<double> tangent;  ///< num_dofs², full symmetric storage, constant pattern
};

/// Energy, internal force and tangent of `cur` (plain MITC3; material.variant must be kMitc3).
NonlinearAssembly assemble_mitc3_nonlinear(const ShellModel& model, const ShellConfiguration& cur);

/// Apply an increment dq (num_dofs): x_a += Δu_a, frame_a ← exp((α v1 + β v2)×) frame_a.
void apply_increment(ShellConfiguration& cur, const Eigen::VectorXd& dq);

struct NewtonOptions {
  double tolerance = 1e-9;  ///< converged when ‖r_free‖∞ ≤ tolerance · max(|f_ext|, |f_int|)
  /// or when the last increment ‖Δq‖∞ ≤ increment_tolerance (lengths scaled by the model size,
  /// rotations in radians) with ‖r_free‖ ≤ 1e3 · tolerance: the round-off floor of thin shells.
  double increment_tolerance = 1e-11;
  int max_iterations = 30;
  void validate() const;  ///< throws std::invalid_argument
};

struct NewtonResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;              ///< final relative residual
  SparseStatus status;                ///< sparse solver outcome of the last factorisation
  int indefinite_factorizations = 0;  ///< iterates whose tangent was indefinite (solved by LDLᵀ)
  std::string message;
};

/// External load as a function of the current configuration (follower or not), num_dofs.
using LoadFunction = std::function<Eigen::VectorXd(const ShellConfiguration&)>;

/// Newton on the free DOFs (fixed DOFs keep their current values) from `cur`, updated in place.
/// The load's own stiffness is not included (exact for dead loads and for moments whose axis
/// stays normal to the plane of the motion).
/// Why this is not the capsule wall's rotation Newton (ShellWallSolver): here translations and
/// rotations are unknown together under an external load, so the globalisation is the load
/// ramp (load_stepping.hpp: halve the increment when Newton fails) — an energy line search
/// cannot serve, because W − f·u ignores the work of end moments on rotations (the rollup
/// broke with one). The capsule wall solves only the rotations at fixed positions, where W_bs
/// itself is the merit function: it shifts an indefinite tangent and halves a step that raises
/// W_bs. Both share the element (mitc3.hpp) and the configuration update.
NewtonResult solve_newton(const ShellModel& model, ShellConfiguration& cur, const LoadFunction& load,
                          const DofConstraints& c, const NewtonOptions& o, CholmodSolver& solver);

}  // namespace capsim::wall
