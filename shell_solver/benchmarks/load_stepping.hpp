// Load-controlled path following for the geometrically nonlinear benchmarks: the load factor
// λ goes from 0 to 1 through the grid k/steps; each increment is one Newton solve
// (solve_newton, the static equilibrium of seed Eq. 3.18–3.22 with a prescribed load) from the
// last converged state. An increment whose Newton fails is retried from that state with half
// the increment (up to max_halvings in a row); after a success the increment doubles again,
// never past the next grid point, so every grid fraction k/steps is on the path.
#pragma once

#include <functional>
#include <string>

#include "shell_solver/nonlinear_shell.hpp"

namespace capsim::wall {

struct LoadSteppingOptions {
  int steps = 20;         ///< nominal increments Δλ = 1/steps, ≥ 1
  int max_halvings = 10;  ///< consecutive halvings of one increment before giving up, ≥ 0
  /// First increment, as a fraction of 1/steps (the increments then double up to 1/steps):
  /// Newton without a line search does not find the large-rotation state from the flat one.
  double first_increment = 1.0 / 64.0;
  /// Newton options; `tolerance` is taken relative to the load at λ = 1 (it is divided by λ).
  NewtonOptions newton{1e-9, 1e-11, 20};
  void validate() const;  ///< throws std::invalid_argument
};

struct LoadSteppingResult {
  bool ok = false;
  std::string message;                   ///< "ok" or why the path stopped
  double lambda = 0.0;                   ///< last converged load factor
  int newton_iterations = 0;             ///< total, failed attempts included
  int increments = 0;                    ///< converged increments
  int failed_increments = 0;             ///< Newton failures (each followed by a halving)
  int max_iterations_per_increment = 0;  ///< over the converged increments
};

/// Follow the load path λ ∈ [0, 1] from `cur` (updated in place): load_at(λ) gives the load of
/// that factor; on_converged(λ, cur, newton) is called after every converged increment.
LoadSteppingResult follow_load_path(
    const ShellModel& model, ShellConfiguration& cur, const DofConstraints& c,
    const std::function<LoadFunction(double)>& load_at,
    const std::function<void(double, const ShellConfiguration&, const NewtonResult&)>& on_converged,
    const LoadSteppingOptions& o);

}  // namespace capsim::wall
