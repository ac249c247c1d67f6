// Rollup of a cantilever strip by an end moment (geometrically nonlinear MITC3): the exact
// solution is a circular arc of curvature κ = M/EI; M = 2πEI/L closes the strip into a circle.
// Tip (s = L) exact: u_x = sin(κL)/κ − L, u_z = −(1 − cos κL)/κ, rotation κL (moment about +e_y).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "shell_solver/benchmarks/benchmark_grid.hpp"
#include "shell_solver/benchmarks/linear_benchmarks.hpp"
#include "shell_solver/nonlinear_shell.hpp"

namespace capsim::wall {

BenchmarkResult run_rollup(const BenchmarkOptions& o) {
  o.validate();
  const int steps = o.steps;
  using V3 = Eigen::Vector3d;
  const auto t0 = std::chrono::steady_clock::now();
  const double L = 12.0, b = 1.0, t_ref = 0.1, E = 1.2e6;
  const double t = o.thickness > 0.0 ? o.thickness : t_ref;
  const double EI = E * b * t * t * t / 12.0;
  const double M_max = 2.0 * std::numbers::pi * EI / L;
  Mitc3Material mat{E, 0.0, t};
  mat.variant = Mitc3Variant::kMitc3;  // the nonlinear element is plain MITC3

  const benchmark_detail::Grid g{o.n, 2};
  const ShellModel model = benchmark_detail::make_grid(
      g, [&](double x, double y) { return V3(x * L, y * b, 0); }, [](double, double) { return V3::UnitZ(); },
      [](double, double) { return V3::UnitX(); }, mat);
  DofConstraints c(model.num_dofs());
  for (int j = 0; j <= g.n2; ++j)
    for (int k = 0; k < 5; ++k) c.fix(5 * g.node(0, j) + k);
  // End moment about e_y, distributed over the end nodes by the trapezoidal rule.
  std::vector<std::pair<int, double>> end;
  for (int j = 0; j <= g.n2; ++j) end.emplace_back(g.node(g.n1, j), (j == 0 || j == g.n2 ? 0.5 : 1.0) / g.n2);
  const int tip = g.node(g.n1, g.n2 / 2);

  BenchmarkResult r;
  r.name = "rollup";
  r.n = o.n;
  r.thickness = t;
  r.reference = 2.0 * std::numbers::pi;
  r.element = "mitc3";
  r.path_names = {"tip_ux", "tip_uz", "tip_rotation"};
  r.status = "ok";
  ShellConfiguration cur = ShellConfiguration::reference(model);
  CholmodSolver solver;
  NewtonOptions newton;
  double angle = 0.0, psi_prev = 0.0;
  // Load control: `steps` equal increments; an increment whose Newton fails is retried as two
  // halves (up to 6 times), so the path may hold extra load fractions.
  double lambda = 0.0, dlambda = 1.0 / steps;
  int halvings = 0;
  while (lambda < 1.0 - 1e-12) {
    const double target = std::min(1.0, lambda + dlambda);
    const double M = target * M_max;
    const LoadFunction load = [&](const ShellConfiguration& s) {
      Eigen::VectorXd f = Eigen::VectorXd::Zero(model.num_dofs());
      for (const auto& [k, w] : end) {
        f(5 * k + 3) = M * w * V3::UnitY().dot(s.frames[k].v1);
        f(5 * k + 4) = M * w * V3::UnitY().dot(s.frames[k].v2);
      }
      return f;
    };
    const ShellConfiguration saved = cur;
    const NewtonResult nr = solve_newton(model, cur, load, c, newton, solver);
    r.newton_iterations += nr.iterations;
    if (!nr.converged) {
      cur = saved;
      if (++halvings > 6) {
        r.status = "load fraction " + std::to_string(target) + ": " + nr.message;
        break;
      }
      dlambda *= 0.5;
      continue;
    }
    lambda = target;
    const V3 V = cur.frames[tip].vn;
    const double psi = std::atan2(V.x(), V.z());
    angle += std::remainder(psi - psi_prev, 2.0 * std::numbers::pi);
    psi_prev = psi;
    const double kappa = lambda * 2.0 * std::numbers::pi / L;
    PathPoint p;
    p.load_fraction = lambda;
    p.values = {cur.x(tip, 0) - model.X(tip, 0), cur.x(tip, 2) - model.X(tip, 2), angle};
    p.exact = {std::sin(kappa * L) / kappa - L, -(1.0 - std::cos(kappa * L)) / kappa, kappa * L};
    r.path.push_back(p);
  }
  r.dofs = c.num_free();
  r.value = r.status == "ok" ? angle : std::nan("");
  r.normalized = r.value / r.reference;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace capsim::wall
