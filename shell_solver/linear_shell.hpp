// Linear static MITC3 shell: assembly of the global stiffness K and load f over a triangle
// mesh with nodal director frames, and the solve K u = f with fixed DOFs eliminated
// (CHOLMOD, seed Eq. 3.13–3.17 with a prescribed load instead of a fluid one).
// Convention: global DOFs are node-major, 5 per node: index 5i + k, k = 0..2 displacement
// components, k = 3, 4 the rotations α, β about the node's v1, v2 (see mitc3.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "shell_solver/elements/mitc3.hpp"
#include "shell_solver/sparse/cholmod_solver.hpp"

namespace capsim::wall {

struct ShellModel {
  Eigen::MatrixX3d X;                 ///< #nodes×3 reference mid-surface positions
  Eigen::MatrixX3i triangles;         ///< #elements×3 node indices
  std::vector<DirectorFrame> frames;  ///< #nodes director frames
  Mitc3Material material;
  int num_nodes() const { return static_cast<int>(X.rows()); }
  int num_dofs() const { return 5 * num_nodes(); }
  /// Element geometry of element e.
  Mitc3Geometry element(int e) const;
  /// Throws std::invalid_argument on inconsistent sizes or indices.
  void validate() const;
};

/// Global stiffness (num_dofs² , full symmetric storage, compressed).
Eigen::SparseMatrix<double> assemble_mitc3_stiffness(const ShellModel& model);
/// Consistent load of a uniform traction q (per unit area) on every element.
Eigen::VectorXd assemble_surface_load(const ShellModel& model, const Eigen::Vector3d& q);

/// Constraints: fixed[d] = true fixes DOF d to value[d].
struct DofConstraints {
  std::vector<bool> fixed;  ///< num_dofs
  Eigen::VectorXd value;    ///< num_dofs prescribed values (read where fixed)
  explicit DofConstraints(int num_dofs) : fixed(num_dofs, false), value(Eigen::VectorXd::Zero(num_dofs)) {}
  void fix(int dof, double v = 0.0) {
    fixed.at(dof) = true;
    value(dof) = v;
  }
  int num_free() const;
};

struct LinearSolveResult {
  Eigen::VectorXd u;    ///< num_dofs, fixed entries equal the prescribed values
  SparseStatus status;  ///< CHOLMOD outcome (not SPD: a mechanism left unconstrained)
  int free_dofs = 0;
};

/// Free-DOF numbering: map[d] = index among the free DOFs, −1 for a fixed DOF; returns the count.
int number_free_dofs(const DofConstraints& c, std::vector<int>& map);
/// Upper triangle of K restricted to the free DOFs (map from number_free_dofs), compressed.
Eigen::SparseMatrix<double> restrict_upper(const Eigen::SparseMatrix<double>& K, const std::vector<int>& map, int nf);

/// Solve K u = f on the free DOFs with the fixed ones prescribed.
LinearSolveResult solve_linear_static(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& f,
                                      const DofConstraints& c);

}  // namespace capsim::wall
