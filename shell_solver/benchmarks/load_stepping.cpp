#include "shell_solver/benchmarks/load_stepping.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace capsim::wall {

void LoadSteppingOptions::validate() const {
  if (steps < 1) throw std::invalid_argument("LoadSteppingOptions.steps must be >= 1, got " + std::to_string(steps));
  if (!(first_increment > 0.0 && first_increment <= 1.0))
    throw std::invalid_argument("LoadSteppingOptions.first_increment must be in (0, 1], got " +
                                std::to_string(first_increment));
  if (max_halvings < 0)
    throw std::invalid_argument("LoadSteppingOptions.max_halvings must be >= 0, got " + std::to_string(max_halvings));
  newton.validate();
}

LoadSteppingResult follow_load_path(
    const ShellModel& model, ShellConfiguration& cur, const DofConstraints& c,
    const std::function<LoadFunction(double)>& load_at,
    const std::function<void(double, const ShellConfiguration&, const NewtonResult&)>& on_converged,
    const LoadSteppingOptions& o) {
  o.validate();
  LoadSteppingResult r;
  CholmodSolver solver;  // the sparsity pattern is fixed: analysed once, reused by every Newton
  const double nominal = 1.0 / o.steps;
  double dlambda = nominal * o.first_increment;
  int halvings = 0;
  int grid = 0;  // last grid point k/steps reached
  while (grid < o.steps) {
    const double next_grid = double(grid + 1) / o.steps;
    const bool to_grid = r.lambda + dlambda >= next_grid - 1e-12 * nominal;
    const double target = to_grid ? next_grid : r.lambda + dlambda;
    const ShellConfiguration saved = cur;
    // solve_newton's residual is relative to the current load; the round-off floor of the
    // internal force is not, so measure the residual against the load at λ = 1 (tolerance/λ).
    NewtonOptions newton = o.newton;
    newton.tolerance = o.newton.tolerance / target;
    const NewtonResult nr = solve_newton(model, cur, load_at(target), c, newton, solver);
    r.newton_iterations += nr.iterations;
    if (!nr.converged) {
      cur = saved;
      ++r.failed_increments;
      if (++halvings > o.max_halvings) {
        r.message = "load factor " + std::to_string(target) + " after " + std::to_string(o.max_halvings) +
                    " halvings: " + nr.message;
        return r;
      }
      dlambda *= 0.5;
      continue;
    }
    halvings = 0;
    r.lambda = target;
    ++r.increments;
    r.max_iterations_per_increment = std::max(r.max_iterations_per_increment, nr.iterations);
    if (to_grid) ++grid;
    on_converged(target, cur, nr);
    dlambda = std::min(nominal, 2.0 * dlambda);
  }
  r.ok = true;
  r.message = "ok";
  return r;
}

}  // namespace capsim::wall
