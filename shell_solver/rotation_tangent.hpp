// The linear algebra of the shell wall's Newton on the rotations (Eq. 3.19–3.22): R_θ and the
// rotation tangent assembled from the element responses into a pattern computed once per mesh,
// and the increment K dθ = −R_θ solved by block-Jacobi conjugate gradients
// (sparse/block_jacobi_cg.hpp), with the Cholesky factor — shifted until positive definite —
// where CG meets negative curvature (a tangent far from equilibrium) or does not converge.
// Every sum runs in element order, so the results do not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "geometry/mesh.hpp"
#include "shell_solver/elements/mitc3_rotations.hpp"
#include "shell_solver/sparse/cholmod_solver.hpp"

namespace capsim::wall {

class RotationTangent {
 public:
  /// The pattern of 2 rotations per node coupled through the elements T of an n-node mesh.
  RotationTangent(const geo::Triangles& T, int n);

  /// R_θ (2n, node i at 2i, 2i+1) from the gradients of `el` (element order of T); with
  /// `with_tangent`, also the tangent from their rotation–rotation hessians.
  void assemble(const std::vector<Mitc3RotationResponse>& el, Eigen::VectorXd& R, bool with_tangent);

  /// max |K_kk| of the last assembled tangent.
  double max_diagonal() const;

  /// dθ = −K⁻¹ R for the last assembled tangent: CG unless `direct`, else (or on CG's failure)
  /// the Cholesky factor of K + shift I with the smallest shift in {0, 1e-4, 1e-3, …} × max |K_kk|
  /// that is positive definite (`shift` returns it). A non-empty string is the failure
  /// (a string below orchestrator/'s Status, as LoadSolver::solve; [[nodiscard]] keeps it checked).
  [[nodiscard]] std::string solve(const Eigen::VectorXd& R, bool direct, Eigen::MatrixXd& dth, double& shift);

  /// CG iterations of the last solve (0 when it went to the Cholesky factor).
  int cg_iterations() const { return cg_iterations_; }

 private:
  geo::Triangles T_;
  Eigen::SparseMatrix<double> K_;  // both triangles; CHOLMOD reads the upper one
  std::vector<int> slot_;          // slot_[36 e + 6 (2a + i) + 2b + j]: value index of that entry
  CholmodSolver cholesky_;
  int cg_iterations_ = 0;
};

}  // namespace capsim::wall
