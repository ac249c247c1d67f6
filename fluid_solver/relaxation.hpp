// The seed's relaxed fixed-point iteration for λ ≠ 1 (Eq. 3.23–3.25):
//   v ← ω F(v) + (1 − ω) v,   F(v) = v∞ − S q/(8π) + (1−λ)/(8π) D v,
// with ω = 1.8/(1+λ) (Foessel et al. 2011) and stop when max_i |v^{n+1} − v^n| < ω·tol
// (the seed: tol = 1e-6; the ∞-norm over all node components).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

#include "common/deadline.hpp"

namespace capsim::fluid {

struct RelaxationOptions {
  double omega = 1.0;         ///< relaxation factor ω
  double tolerance = 1e-6;    ///< stop when ‖Δv‖∞ < ω·tolerance
  int max_iterations = 500;   ///< applications of F at most
  common::Deadline deadline;  ///< checked before every application of F; default: none
};

struct RelaxationReport {
  bool converged = false;
  int iterations = 0;
  double last_step = 0.0;          ///< ‖v^{n+1} − v^n‖∞ of the last iteration
  double residual_norm = 0.0;      ///< ‖F(v^n) − v^n‖₂ = ‖Δv‖₂/ω of the last iteration
  bool deadline_exceeded = false;  ///< stopped by options.deadline (v: the last iterate)
  std::string message;
};

/// Fv = F(v)
using FixedPointMap = std::function<void(const Eigen::VectorXd& v, Eigen::VectorXd& Fv)>;

/// Iterate from the initial guess in v (warm start); v holds the last iterate on exit.
RelaxationReport relax(const FixedPointMap& F, Eigen::VectorXd& v, const RelaxationOptions& o);

}  // namespace capsim::fluid
