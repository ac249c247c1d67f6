// Restarted, matrix-free GMRES(m) (Saad & Schultz 1986) for the second-kind boundary integral
// equation of λ ≠ 1 (seed Eq. 2.74 written as (I − (1−λ)/(8π) D) v = v∞ − S q/(8π)).
// Modified Gram–Schmidt, Givens rotations; all vector reductions run serially in a fixed
// order, so the iterates do not depend on the thread count of the operator.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

#include "common/deadline.hpp"

namespace capsim::fluid {

struct GmresOptions {
  int restart = 30;           ///< Krylov dimension before a restart
  int max_iterations = 200;   ///< operator applications at most
  double tolerance = 1e-8;    ///< stop when ‖b − A x‖₂ ≤ tolerance ‖b‖₂
  common::Deadline deadline;  ///< checked before every operator application; default: none
};

struct GmresReport {
  bool converged = false;
  int iterations = 0;              ///< operator applications (the initial residual excluded)
  double residual = 0.0;           ///< final ‖b − A x‖₂ / ‖b‖₂ (GMRES recurrence when converged)
  bool deadline_exceeded = false;  ///< stopped by options.deadline (x: the last iterate)
  std::string message;
};

/// y = A x
using LinearOperator = std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& y)>;

/// Solve A x = b; x holds the initial guess on entry (warm start) and the solution on exit.
GmresReport gmres(const LinearOperator& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, const GmresOptions& options);

}  // namespace capsim::fluid
